"""`switcher:left|right|random`: a person who commits to a side, then changes their mind.

They start out committed to `first` (`random`: drawn from their generator at reset) and walk
around the obstacles on that side as the committed person does. When they, or the stick
centre, come within `switch_distance` of the first obstacle along the obstacle-goal axis, they
change their mind once and take the other side for the rest of the trial (still not walking
into the obstacle: `SideWalker.guard`; and, as anyone, keeping the stick off it and, with a
finite `committed.give_way`, taking the side of a robot that will not give way, after which
they change their mind no more). Their first side leans to the side their end starts on
(`committed.side_lean`). This is the partner who tests whether the robot follows a change of
plan, and what a late change costs.

`--set switcher.switch_distance=0.8` sets when; `--set committed.KEY=VALUE` how they walk.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from agents.config import apply_overrides
from agents.humans.carrying import robot_base
from agents.humans.committed import SIDES, CommittedConfig
from agents.humans.foresight import GiveWay, p_left, side_lean
from agents.humans.gait import HeadMotion, head_from
from agents.humans.side_walker import SideWalker
from agents.registry import UnknownNameError
from agents.types import HumanCommand, Observation

if TYPE_CHECKING:
    from scenes.model import Scene

__all__ = ["SwitcherConfig", "SwitcherPerson", "make_switcher"]

OTHER = {"left": "right", "right": "left"}


@dataclass(frozen=True, slots=True)
class SwitcherConfig:
    """When the switcher changes their mind (`--set switcher.KEY=VALUE`).

    Attributes:
        first: the side they start with: "left", "right" or "random" (drawn at reset).
        switch_distance: they switch when they or the stick centre (whichever is nearer)
            come this close to the first obstacle along its axis, m.
        walk: how they walk (the committed person's settings).
    """

    first: str = "random"
    switch_distance: float = 1.1  # m
    walk: CommittedConfig = field(default_factory=CommittedConfig)

    def __post_init__(self) -> None:
        if self.first not in SIDES:
            raise ValueError(f"first: expected one of {', '.join(SIDES)}, got {self.first!r}")
        if not self.switch_distance >= 0:
            raise ValueError(f"switch_distance: expected a number >= 0, got {self.switch_distance}")


class SwitcherPerson:
    """HumanInput: one side first, the other after `switch_distance`; see the module docstring.

    Attributes: `side` (the side now), `switched_at` (s, or None).
    """

    def __init__(
        self, config: SwitcherConfig | None = None, head: HeadMotion | None = None
    ) -> None:
        self.config = config or SwitcherConfig()
        self.head = head if head is not None else HeadMotion()
        self.yielding = GiveWay(self.config.walk.give_way)
        self.name = f"switcher:{self.config.first}"
        self.walker = SideWalker(self.config.walk)
        self.side = "left" if self.config.first == "random" else self.config.first
        self.switched_at: float | None = None

    def reset(self, scene: Scene, start: str, rng: np.random.Generator) -> None:
        """Draw (or take) the first side and plan both sides from the start."""
        self.walker.reset(scene, start, rng)
        first = self.config.first
        left = p_left(side_lean(scene, start, self.config.walk.side_lean))
        self.side = first if first != "random" else ("left" if rng.random() < left else "right")
        self.switched_at = None
        self.yielding.reset()

    def read(self, obs: Observation) -> HumanCommand:
        """Walk the current side; switch once when the obstacle is `switch_distance` away."""
        w = self.walker
        mine = self.switched_at is None and self.yielding.gave_way == 0  # not yet changed
        if mine and w.scene is not None and w.scene.obstacles:
            x, y = w.stick_xy(obs)
            hx, hy, _ = obs.tf_map_human
            near = min(w.distance_to_obstacle(x, y), w.distance_to_obstacle(hx, hy))
            if near <= self.config.switch_distance:
                self.side, self.switched_at = OTHER[self.side], obs.t
        if w.scene is not None:
            base = robot_base(obs)
            self.side = self.yielding.side(obs.t, self.side, w.sides["left"].passes, base)
        return HumanCommand(*w.command(obs, self.side))


def make_switcher(
    variant: str | None, overrides: Mapping[str, Mapping[str, Any]]
) -> SwitcherPerson:
    """Registry factory: `switcher` (random first side), `switcher:left`, `switcher:right`."""
    first = variant or "random"
    if first not in SIDES:
        raise UnknownNameError(
            f"unknown person 'switcher:{variant}'; expected one of: switcher, "
            + ", ".join(f"switcher:{s}" for s in SIDES)
        )
    walk = apply_overrides(CommittedConfig(), overrides.get("committed"), "committed")
    cfg = apply_overrides(
        SwitcherConfig(first=first, walk=walk), overrides.get("switcher"), "switcher"
    )
    return SwitcherPerson(cfg, head_from(overrides))
