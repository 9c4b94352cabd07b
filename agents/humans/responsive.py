"""`responsive`: a person who reads the team's strategy from the robot and can be led.

This is the partner IC-MPC assumes. The person has no side of their own at first: they walk
straight ahead (along the obstacle-goal direction, keeping the robot's pace along the stick)
and watch two cues, as they were `reaction_delay` seconds ago:

* the stick's lateral motion as the robot moves it: the velocity of the robot's end of the
  stick across the obstacle-goal axis (positive toward the LEFT side, method.md §1), over
  0.2 s, in units of `cue_speed` and clipped to ±1 (their own end's motion is their own doing,
  not a cue to the robot's mind);
* the robot's heading: the lateral component of the base's unit heading (±1 when it faces
  straight across), weighted by `heading_weight`.

They integrate the cues into a leaky log-odds of LEFT against RIGHT,
dL/dt = gain · (motion + heading_weight · heading) − (L − bias) / memory, starting at `bias`,
and commit to a side once P(LEFT) = sigmoid(L) or P(RIGHT) reaches `threshold`. While
undecided they edge forward along the axis at the pace of the robot's end, at most
`undecided_speed`. A person still undecided when they or the stick centre come within
`decide_distance` of the first obstacle (along the axis) commits to the more likely side (on
L = 0: the side the stick is on, LEFT on a tie). Once committed they keep the side and walk
around every obstacle on it as the committed person does
(`agents.humans.committed.CommittedHuman`, walking settings from the `committed` section),
and, like anyone, they do not walk into an obstacle in their lane (`SideWalker.guard`), keep
the stick off it (`agents.humans.foresight.guard_stick`) and, with a finite
`committed.give_way`, take the side of a robot that will not give way. Their lean `bias` is
joined by the lean to the side their end starts on (`committed.side_lean`). The cues are the
person's own reading of the motion, not the robot's inference model, so a robot is not
rewarded for matching its own model of the person.

`--set responsive.KEY=VALUE` sets the decision parameters below; `--set committed.KEY=VALUE`
the walking ones (speed, acceleration, clearances).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from agents.config import apply_overrides
from agents.humans.carrying import robot_base, robot_end
from agents.humans.committed import CommittedConfig
from agents.humans.foresight import GiveWay, side_lean
from agents.humans.gait import HeadMotion, head_from
from agents.humans.side_walker import SideWalker
from agents.types import HumanCommand, Observation

if TYPE_CHECKING:
    from scenes.model import Scene

__all__ = ["ResponsiveConfig", "ResponsivePerson", "SideWalker", "make_responsive"]


MOTION_WINDOW = 0.2  # s, the stick's lateral velocity is a difference over this window


@dataclass(frozen=True, slots=True)
class ResponsiveConfig:
    """How the responsive person decides (`--set responsive.KEY=VALUE`).

    Attributes:
        reaction_delay: the person acts on what they saw this long ago, s.
        threshold: P(side) at which they commit, in (0.5, 1).
        gain: log-odds per second for a full cue (stick crossing at `cue_speed`), 1/s.
        heading_weight: weight of the robot's heading cue against the stick's motion.
        memory: time constant over which old evidence fades (the leak), s.
        bias: the person's own lean before seeing anything, log-odds of LEFT (0 = none).
        decide_distance: commit at the latest when the person or the stick centre (whichever
            is nearer) is this close to the first obstacle along the obstacle-goal axis, m.
        cue_speed: lateral speed of the robot's end that counts as a full cue, m/s.
        undecided_speed: the most they walk at while undecided (edging forward, keeping at
            most the pace of the robot's end along the axis), m/s.
        walk: how they walk (the committed person's settings, `--set committed.KEY=VALUE`).
    """

    reaction_delay: float = 0.4  # s
    threshold: float = 0.8  # probability
    gain: float = 3.0  # 1/s
    heading_weight: float = 2.0  # dimensionless
    memory: float = 2.0  # s
    bias: float = 0.0  # log-odds
    decide_distance: float = 1.0  # m
    cue_speed: float = 0.1  # m/s
    undecided_speed: float = 0.15  # m/s
    walk: CommittedConfig = field(default_factory=CommittedConfig)

    def __post_init__(self) -> None:
        if not 0.5 < self.threshold < 1.0:
            raise ValueError(f"threshold: expected a probability in (0.5, 1), got {self.threshold}")
        for name in ("gain", "memory", "cue_speed"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name}: expected a positive number, got {getattr(self, name)}")
        for name in ("reaction_delay", "heading_weight", "decide_distance"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name}: expected a number >= 0, got {getattr(self, name)}")


def _sigmoid(x: float) -> float:
    return 1.0 / (1.0 + math.exp(-x)) if x > -700 else 0.0


class ResponsivePerson:
    """HumanInput: goes straight while undecided, commits once confident; see the module doc.

    Attributes after `read`: `log_odds` (LEFT vs RIGHT), `p_left`, `side` (None until
    committed), `decided_at` (s, or None).
    """

    name = "responsive"

    def __init__(
        self, config: ResponsiveConfig | None = None, head: HeadMotion | None = None
    ) -> None:
        self.config = config or ResponsiveConfig()
        self.head = head if head is not None else HeadMotion()
        self.yielding = GiveWay(self.config.walk.give_way)
        self.walker = SideWalker(self.config.walk)
        self.log_odds = self.config.bias
        self._lean = self.config.bias  # the bias plus the lean to the side they start on
        self.side: str | None = None
        self.decided_at: float | None = None
        self._seen: deque[tuple[float, float, float]] = deque()  # t, robot's end x, y
        self._cues: deque[tuple[float, float]] = deque()  # t, cue
        self._t = 0.0

    @property
    def p_left(self) -> float:
        """The person's current P(LEFT)."""
        return _sigmoid(self.log_odds)

    def reset(self, scene: Scene, start: str, rng: np.random.Generator) -> None:
        """Forget the last trial; plan both sides."""
        self.walker.reset(scene, start, rng)
        self._lean = self.config.bias + side_lean(scene, start, self.config.walk.side_lean)
        self.log_odds, self.side, self.decided_at = self._lean, None, None
        self.yielding.reset()
        self._seen.clear()
        self._cues.clear()
        self._t = 0.0

    def _cue(self, obs: Observation) -> float:
        """This tick's evidence for LEFT (> 0) or RIGHT (< 0), before the reaction delay."""
        cfg, w = self.config, self.walker
        sc = w.scene
        assert sc is not None
        x, y, _, _ = robot_end(obs, sc.wrist_xy)
        self._seen.append((obs.t, x, y))
        while len(self._seen) > 2 and self._seen[1][0] <= obs.t - MOTION_WINDOW:
            self._seen.popleft()
        t0, x0, y0 = self._seen[0]
        motion = 0.0
        if obs.t - t0 > 1e-9:
            v_lat = w.lateral(x - x0, y - y0) / (obs.t - t0)
            motion = max(-1.0, min(1.0, v_lat / cfg.cue_speed))
        th = obs.tf_map_robot[2]
        return motion + cfg.heading_weight * w.lateral(math.cos(th), math.sin(th))

    def _update(self, obs: Observation) -> None:
        cfg = self.config
        self._cues.append((obs.t, self._cue(obs)))
        seen_at = obs.t - cfg.reaction_delay
        while len(self._cues) > 1 and self._cues[1][0] <= seen_at + 1e-9:
            self._cues.popleft()
        dt = max(0.0, obs.t - self._t)
        self._t = obs.t
        if self._cues[0][0] > seen_at + 1e-9:
            return  # nothing seen long enough ago yet
        cue = self._cues[0][1]
        self.log_odds += dt * (cfg.gain * cue - (self.log_odds - self._lean) / cfg.memory)
        p = self.p_left
        if p >= cfg.threshold or 1.0 - p >= cfg.threshold:
            self._commit("left" if p >= 0.5 else "right", obs)

    def _commit(self, side: str, obs: Observation) -> None:
        self.side, self.decided_at = side, obs.t

    def _deadline(self, obs: Observation) -> None:
        w = self.walker
        x, y = w.stick_xy(obs)
        hx, hy, _ = obs.tf_map_human
        near = min(w.distance_to_obstacle(x, y), w.distance_to_obstacle(hx, hy))
        if near > self.config.decide_distance:
            return
        if self.log_odds != 0.0:
            self._commit("left" if self.log_odds > 0 else "right", obs)
            return
        ox, oy, _, _ = w.axis
        self._commit("left" if w.lateral(x - ox, y - oy) >= 0.0 else "right", obs)

    def read(self, obs: Observation) -> HumanCommand:
        """Update the belief, commit when confident or out of room, and walk."""
        if self.side is None:
            self._update(obs)
        if self.side is None:
            self._deadline(obs)
        w = self.walker
        if self.side is not None and w.scene is not None:
            base = robot_base(obs)
            self.side = self.yielding.side(obs.t, self.side, w.sides["left"].passes, base)
        return HumanCommand(*self.walker.command(obs, self.side, self.config.undecided_speed))


def make_responsive(
    variant: str | None, overrides: Mapping[str, Mapping[str, Any]]
) -> ResponsivePerson:
    """Registry factory: `responsive` (no variants)."""
    from agents.registry import UnknownNameError

    if variant:
        raise UnknownNameError(f"unknown person 'responsive:{variant}'; expected: responsive")
    walk = apply_overrides(CommittedConfig(), overrides.get("committed"), "committed")
    cfg = apply_overrides(ResponsiveConfig(walk=walk), overrides.get("responsive"), "responsive")
    return ResponsivePerson(cfg, head_from(overrides))
