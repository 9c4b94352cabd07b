"""The carry profile in the lab: a person on the keyboard who passes right from the side start."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from agents.types import HumanCommand, Observation

pytest.importorskip("pymunk")

WALK = 0.5  # m/s, the keyboard's walking speed (sandbox.input)


class KeyboardWalker:
    """A person at the keyboard: taps the arrow key (one of 8 directions, at the keyboard's
    walking speed) that points nearest to the next waypoint, in bursts of `burst` s with
    pauses of `pause` s between them, as one walks a stick with a slow robot. Waypoints
    (m) are passed once within 0.3 m. Feels nothing of the stick."""

    name = "keyboard-walker"

    def __init__(
        self, waypoints: list[tuple[float, float]], burst: float = 0.6, pause: float = 0.4
    ) -> None:
        self.route, self.burst, self.pause = list(waypoints), burst, pause
        self.todo: list[tuple[float, float]] = []

    def reset(self, scene: Any, start: str, rng: np.random.Generator) -> None:
        self.todo = list(self.route)

    def read(self, obs: Observation) -> HumanCommand:
        x, y, _ = obs.tf_map_human
        while len(self.todo) > 1 and math.hypot(self.todo[0][0] - x, self.todo[0][1] - y) < 0.3:
            self.todo.pop(0)
        if obs.t % (self.burst + self.pause) >= self.burst:
            return HumanCommand(0.0, 0.0)
        tx, ty = self.todo[0]
        key = round(math.atan2(ty - y, tx - x) / (math.pi / 4)) * (math.pi / 4)
        return HumanCommand(WALK * math.cos(key), WALK * math.sin(key))


# from the side start the person (x = 0.04) heads down and away from the box (the key down-left),
# walks down its -x side, then to the goal
RIGHT_OF_THE_BOX = [(-0.3, 0.9), (-0.3, -0.7), (0.5, -2.5)]


def keyboard_trial(robot: str, seed: int) -> tuple[str, float, float]:
    """(outcome, winding of the stick centre at the end, the most entropy after passing)."""
    from sandbox.trial import TrialSpec, build_trial

    spec = TrialSpec(
        robot=robot, human="committed:right", start="side", out=None, max_time=60.0, seed=seed
    )
    run = build_trial(spec, human=KeyboardWalker(RIGHT_OF_THE_BOX))
    run.reset()
    w, h_after = 0.0, 0.0
    while not run.done:
        tick = run.step()
        if tick.decided and "winding" in tick.info:
            w = float(tick.info["winding"][0])
            if abs(w) >= 0.25:
                h_after = max(h_after, float(tick.info["entropy_bits"]))
    assert run.outcome is not None
    return run.outcome.kind, w, h_after


def test_a_person_on_the_keyboard_passes_right_from_the_side_start() -> None:
    # the side start puts the robot on the box's +x side and the person on its -x side, the
    # stick across the box: the team has to swing round so that the whole stick passes right
    kind, w, h_after = keyboard_trial("icmpc:carry", seed=0)
    assert kind == "goal", kind
    assert w >= 0.25, w  # the stick passed on the RIGHT (w > 0)
    assert h_after < 0.1, h_after
