"""CommittedConfig: how a simulated person walks (`--set committed.KEY=VALUE`).

The committed person (`agents.humans.committed`) reads it, and every person built on their
walking (responsive, switcher, hesitant, the study population) shares it. SI units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["CommittedConfig"]


@dataclass(frozen=True, slots=True)
class CommittedConfig:
    """How the committed person walks (`--set committed.KEY=VALUE`).

    Attributes:
        preferred_speed: walking speed while carrying a long object with a partner, m/s
            (people carrying together walk at about 0.5 to 1.0 m/s).
        max_accel: most the walking velocity changes per second, m/s^2.
        clearance: radius of the person's path round an obstacle beyond its outline, m
            (the person's radius, 0.2 m, plus about 0.25 m of room).
        beyond: how far past an obstacle, toward the goal, the person keeps to its side, m
            (about a stick length, so the trailing stick clears it).
        waypoint_radius: a planned waypoint counts as reached this close, m.
        lead_speed: how much faster than the robot's end the person walks away from it along
            the stick, m/s; 0 keeps its pace (no tug), > 0 leans on the stick.
        margin: within this of the workspace edge the person takes no step further out, m.
        stick_clearance: when the stick or the body comes closer than this to an obstacle,
            the person bends their path toward the chosen side (the more, the closer), m; 0 never.
        personal_space: closer than this to an obstacle's outline the person takes no further
            step toward it, even against the stick, m (their own body, `Scene.person_radius`,
            is kept clear of obstacles like the stick).
        pull_speed: while the robot carries the stick toward the other side, how much faster
            than the robot's end the person walks away from it along the stick, m/s (a pull of
            about m * pull_speed / tau: 0.05 m/s is about 30 N for 70 kg and tau = 0.12 s).
        insist_speed: while they lead the robot's end over to their side, how much faster than
            it they walk away from it along the stick, m/s (0.3 m/s asks for about 175 N, so
            they pull with all of `WorldConfig.person_max_force`, which beats the robot's
            grip: the paper's quasistatic model has both agents move the object); they keep it
            up until they give way (`give_way`).
        look_ahead: how far ahead they foresee the stick's sweep to keep it and their body
            off obstacles (`agents.humans.foresight.guard_stick`), s; 0 never looks.
        stick_margin: the room they keep between the stick (or their body) and an obstacle
            over that look-ahead, m.
        give_way: how long a robot headed past an obstacle on the other side may keep on
            before they take its side (`agents.humans.foresight.GiveWay`), s; inf (the
            default: `committed:left` keeps its side whatever the robot does) never; the
            study population draws it (`population.give_way`).
        side_lean: how much they lean to the side their end starts on, log-odds of LEFT per
            metre of its offset from the obstacle-goal axis (`agents.humans.foresight.side_lean`);
            0 weighs the sides evenly.
    """

    preferred_speed: float = 0.7  # m/s
    max_accel: float = 1.0  # m/s^2
    clearance: float = 0.45  # m
    beyond: float = 0.9  # m
    waypoint_radius: float = 0.3  # m
    lead_speed: float = 0.0  # m/s
    margin: float = 0.25  # m
    stick_clearance: float = 0.3  # m
    personal_space: float = 0.1  # m
    pull_speed: float = 0.05  # m/s
    insist_speed: float = 0.3  # m/s
    look_ahead: float = 1.5  # s
    stick_margin: float = 0.05  # m
    give_way: float = math.inf  # s
    side_lean: float = 0.0  # 1/m (log-odds per metre)

    def __post_init__(self) -> None:
        for name in ("preferred_speed", "max_accel", "waypoint_radius"):
            value = getattr(self, name)
            if not (value > 0 and math.isfinite(value)):
                raise ValueError(f"{name}: expected a positive number, got {value}")
        for name in (
            "clearance",
            "beyond",
            "lead_speed",
            "margin",
            "stick_clearance",
            "personal_space",
            "pull_speed",
            "insist_speed",
            "look_ahead",
            "stick_margin",
        ):
            value = getattr(self, name)
            if not (value >= 0 and math.isfinite(value)):
                raise ValueError(f"{name}: expected a number >= 0, got {value}")
        if not self.give_way >= 0:
            raise ValueError(
                f"give_way: expected a number >= 0 (s; inf: never), got {self.give_way}"
            )
