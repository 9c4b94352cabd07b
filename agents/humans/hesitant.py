"""`hesitant[:SPEC]`: a person who stops their end of the stick in pauses (a stress test).

The study observed that with the Stretch at 0.3 m/s, well below walking speed, participants
"consistently alternate between taking a step and pausing to wait for the robot to cover more
distance". That is what their heads did (the helmet motion capture tracked), and the study
population models it there, with the hands gliding on with the stick
(`agents.humans.gait`). This person instead stops their hands too: they wrap another person
(SPEC, default `responsive`; `left`, `right` and `random` mean `committed:left|right|random`)
and walk its way in bursts: for `step_time` s they walk `step_gain` times as fast as the inner
person would (leaning ahead of the robot's end), then stand still for `pause_time` s, each
duration varied by ±`jitter` (a fraction) from the person's generator, so the stick drags at
every pause. While the robot's base moves at least as fast as `walking_speed` they walk
steadily (the inner person's velocity). The inner person keeps reading every tick, so its
decisions are unaffected by the gait; its helmet is theirs.

`--set hesitant.KEY=VALUE` sets the gait; the inner person reads its own sections.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from agents.config import apply_overrides
from agents.protocols import HumanInput
from agents.types import HumanCommand, Observation

if TYPE_CHECKING:
    from scenes.model import Scene

__all__ = ["HesitantConfig", "HesitantPerson", "make_hesitant"]

SHORTCUTS = {"left": "committed:left", "right": "committed:right", "random": "committed:random"}


@dataclass(frozen=True, slots=True)
class HesitantConfig:
    """The step-and-pause gait (`--set hesitant.KEY=VALUE`).

    Attributes:
        step_time: how long a step lasts, s.
        pause_time: how long they wait between steps, s.
        jitter: each duration is scaled by a uniform draw in [1 - jitter, 1 + jitter].
        step_gain: walking speed in a step relative to the inner person's, (>= 1).
        max_speed: the fastest they step, m/s.
        walking_speed: no pauses while the robot's base is at least this fast, m/s.
    """

    step_time: float = 0.7  # s
    pause_time: float = 0.5  # s
    jitter: float = 0.3  # fraction
    step_gain: float = 1.6  # ratio
    max_speed: float = 1.0  # m/s
    walking_speed: float = 0.7  # m/s

    def __post_init__(self) -> None:
        for name in ("step_time", "pause_time", "max_speed", "walking_speed"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name}: expected a positive number, got {getattr(self, name)}")
        if not 0.0 <= self.jitter < 1.0:
            raise ValueError(f"jitter: expected a fraction in [0, 1), got {self.jitter}")
        if not self.step_gain >= 1.0:
            raise ValueError(f"step_gain: expected a ratio >= 1, got {self.step_gain}")


class HesitantPerson:
    """HumanInput: `inner`'s walk, in steps and pauses; see the module docstring.

    Attributes: `pausing` (True while standing), `pauses` (how many pauses so far).
    """

    def __init__(self, inner: HumanInput, config: HesitantConfig | None = None) -> None:
        self.inner = inner
        self.head = getattr(inner, "head", None)  # the inner person's helmet
        self.config = config or HesitantConfig()
        self.name = f"hesitant:{getattr(inner, 'name', 'person')}"
        self.pausing = False
        self.pauses = 0
        self._phase_end = 0.0
        self._rng: np.random.Generator | None = None

    def _duration(self, base: float) -> float:
        assert self._rng is not None
        j = self.config.jitter
        return base * (1.0 + j * (2.0 * float(self._rng.random()) - 1.0))

    def reset(self, scene: Scene, start: str, rng: np.random.Generator) -> None:
        """Reset the inner person (with its own generator) and start with a step."""
        inner_rng, self._rng = rng.spawn(2)
        self.inner.reset(scene, start, inner_rng)
        self.pausing, self.pauses = False, 0
        self._phase_end = self._duration(self.config.step_time)

    def read(self, obs: Observation) -> HumanCommand:
        """The inner person's velocity, sped up in steps and zero in pauses."""
        cfg = self.config
        cmd = self.inner.read(obs)
        while obs.t >= self._phase_end:
            self.pausing = not self.pausing
            self.pauses += self.pausing
            base = cfg.pause_time if self.pausing else cfg.step_time
            self._phase_end += self._duration(base)
        if abs(obs.v_robot[0]) >= cfg.walking_speed:
            return cmd
        if self.pausing:
            return HumanCommand(0.0, 0.0)
        speed = math.hypot(cmd.vx, cmd.vy)
        target = min(cfg.step_gain * speed, max(cfg.max_speed, speed))
        if speed <= 1e-12:
            return cmd
        k = target / speed
        return HumanCommand(cmd.vx * k, cmd.vy * k)


def make_hesitant(
    variant: str | None, overrides: Mapping[str, Mapping[str, Any]]
) -> HesitantPerson:
    """Registry factory: `hesitant` (a responsive person), `hesitant:left`, `hesitant:SPEC`."""
    from agents.registry import make_human

    spec = SHORTCUTS.get(variant or "", variant or "responsive")
    inner = make_human(spec, overrides)
    return HesitantPerson(
        inner, apply_overrides(HesitantConfig(), overrides.get("hesitant"), "hesitant")
    )
