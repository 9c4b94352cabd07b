"""`responsive`: a person who reads the team's strategy from the robot and can be led.

This is the partner IC-MPC assumes. The person has no side of their own at first: they walk
straight ahead (along the obstacle-goal direction, keeping the robot's pace along the stick)
and watch two cues, as they were `reaction_delay` seconds ago:

* the stick's lateral motion: the stick centre's velocity across the obstacle-goal axis
  (positive toward the LEFT side, method.md §1), over 0.2 s, in units of `cue_speed` and
  clipped to ±1;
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
and, like anyone, they do not walk into an obstacle in their lane (`SideWalker.guard`). The
cues are the person's own reading of the motion, not the robot's inference model, so a robot
is not rewarded for matching its own model of the person.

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
from agents.geometry import stick_pose_scalar
from agents.humans.carrying import limit_accel, robot_end
from agents.humans.committed import CommittedConfig, CommittedHuman
from agents.humans.passing import obstacle_extent
from agents.types import HumanCommand, Observation

if TYPE_CHECKING:
    from scenes.model import Obstacle, Scene

__all__ = ["ResponsiveConfig", "ResponsivePerson", "SideWalker", "make_responsive"]

MOTION_WINDOW = 0.2  # s, the stick's lateral velocity is a difference over this window
UNDECIDED_MIN_SPEED = 0.1  # m/s, an undecided person still edges forward at this speed
PERSON_RADIUS = 0.2  # m, the body the person keeps clear of obstacles
LANE_MARGIN = 0.05  # m, extra room the person keeps from an obstacle ahead
GUARD_TIME = 0.5  # s, the person slows so as to stop LANE_MARGIN short within about this
CROSS_DISTANCE = 1.5  # m, closer than this a person still to cross to their side hangs back
ROBOT_MOVING = 0.05  # m/s, base speed above which the person counts the robot as moving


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
        cue_speed: lateral stick speed that counts as a full cue, m/s.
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


def first_obstacle_axis(scene: Scene, x: float, y: float) -> tuple[float, float, float, float]:
    """(o_x, o_y, along_x, along_y) of the obstacle nearest (x, y): its centre (m) and the unit
    direction from it to the goal. The LEFT side is R(+90°)·along = (−along_y, along_x)."""
    if not scene.obstacles:
        gx, gy = scene.goal
        n = math.hypot(gx - x, gy - y) or 1.0
        return gx, gy, (gx - x) / n, (gy - y) / n
    ob = min(scene.obstacles, key=lambda o: math.hypot(o.centre[0] - x, o.centre[1] - y))
    ox, oy = ob.centre
    gx, gy = scene.goal
    n = math.hypot(gx - ox, gy - oy) or 1.0
    return ox, oy, (gx - ox) / n, (gy - oy) / n


class SideWalker:
    """Walks straight ahead or around the obstacles on one side, with the committed person's
    path-following and pacing; the velocity it returns changes by at most `max_accel`.

    Args:
        walk: the committed person's walking settings.
    """

    def __init__(self, walk: CommittedConfig | None = None) -> None:
        self.walk = walk or CommittedConfig()
        self.sides = {s: CommittedHuman(s, self.walk) for s in ("left", "right")}
        self.axis = (0.0, 0.0, 0.0, -1.0)
        self.cmd = (0.0, 0.0)
        self._t = 0.0
        self.scene: Scene | None = None
        self._extents: list[tuple[Obstacle, float]] = []

    def reset(self, scene: Scene, start: str, rng: np.random.Generator) -> None:
        """Plan both sides from the start; find the first obstacle's axis."""
        self.scene = scene
        for person in self.sides.values():
            person.reset(scene, start, rng)
        st = scene.start(start)
        sx, sy, _ = stick_pose_scalar(st.tf_map_robot, scene.wrist_xy, st.wrist_yaw,
                                      scene.stick_length)  # fmt: skip
        self.axis = first_obstacle_axis(scene, sx, sy)
        self._extents = [(ob, obstacle_extent(ob)) for ob in scene.obstacles]
        self.cmd, self._t = (0.0, 0.0), 0.0

    def guard(
        self, obs: Observation, vx: float, vy: float, side: str | None = None
    ) -> tuple[float, float]:
        """Do not walk into an obstacle. Behind an obstacle and in its lane (laterally within
        its extent plus the body and `LANE_MARGIN`) the speed toward it is limited so that the
        person stops `LANE_MARGIN` short. With a side chosen, a person who still has to cross
        to that side does not advance at all within `CROSS_DISTANCE` of the obstacle while
        the robot moves: they hang back and let the stick swing round until they are out on
        their side (when the robot stops, they walk on rather than wait for ever). Only the
        component toward the obstacle is limited; the sideways part of the step is kept."""
        sc = self.scene
        if sc is None:
            return vx, vy
        hx, hy, _ = obs.tf_map_human
        sign = 0.0 if side is None else (1.0 if side == "left" else -1.0)
        moving = abs(obs.v_robot[0]) > ROBOT_MOVING
        for ob, extent in self._extents:
            ox, oy = ob.centre
            gx, gy = sc.goal
            n = math.hypot(gx - ox, gy - oy) or 1.0
            ax, ay = (gx - ox) / n, (gy - oy) / n
            behind = -((hx - ox) * ax + (hy - oy) * ay)
            lateral = -ay * (hx - ox) + ax * (hy - oy)
            reach = extent + PERSON_RADIUS + LANE_MARGIN
            if behind <= 0.0:
                continue
            if sign and sign * lateral < reach and behind < CROSS_DISTANCE and moving:
                limit = 0.0
            elif abs(lateral) < reach:
                limit = max(0.0, (behind - reach) / GUARD_TIME)
            else:
                continue
            along = vx * ax + vy * ay
            if along > limit:
                vx, vy = vx - (along - limit) * ax, vy - (along - limit) * ay
        return vx, vy

    def stick_xy(self, obs: Observation) -> tuple[float, float]:
        """The stick centre (m) seen from the observation, as the robot computes it."""
        sc = self.scene
        assert sc is not None, "SideWalker used before reset()"
        x, y, _ = stick_pose_scalar(obs.tf_map_robot, sc.wrist_xy, obs.wrist_yaw, sc.stick_length)
        return x, y

    def distance_to_obstacle(self, x: float, y: float) -> float:
        """How far (m) the point (x, y) is behind the first obstacle along its axis (< 0: past)."""
        ox, oy, ax, ay = self.axis
        return -((x - ox) * ax + (y - oy) * ay)

    def lateral(self, vx: float, vy: float) -> float:
        """Component of a vector along the LEFT direction of the first obstacle's axis."""
        _, _, ax, ay = self.axis
        return -ay * vx + ax * vy

    def wrist_speed(self, obs: Observation, ax: float, ay: float) -> float:
        """Speed (m/s) of the robot's end of the stick along the unit direction (ax, ay)."""
        sc = self.scene
        assert sc is not None
        _, _, vx, vy = robot_end(obs, sc.wrist_xy)
        return vx * ax + vy * ay

    def command(
        self, obs: Observation, side: str | None, undecided_speed: float = math.inf
    ) -> tuple[float, float]:
        """The walking velocity (m/s, map): around `side`, or straight ahead when None.

        Straight ahead is along the first obstacle's axis at the pace of the robot's end
        along it (at least `UNDECIDED_MIN_SPEED`, at most the preferred speed): an undecided
        person keeps with their partner rather than swinging the stick around the wrist.
        """
        if side is None and self.scene is not None and self.scene.obstacles:
            _, _, ax, ay = self.axis
            speed = min(max(self.wrist_speed(obs, ax, ay), UNDECIDED_MIN_SPEED),
                        self.walk.preferred_speed, undecided_speed)  # fmt: skip
            tx, ty = speed * ax, speed * ay
        else:
            target = self.sides[side or "left"].read(obs)
            tx, ty = target.vx, target.vy
        tx, ty = self.guard(obs, tx, ty, side)
        dt = max(0.0, obs.t - self._t)
        self._t = obs.t
        self.cmd = limit_accel(self.cmd, (tx, ty), self.walk.max_accel, dt)
        return self.cmd


def _sigmoid(x: float) -> float:
    return 1.0 / (1.0 + math.exp(-x)) if x > -700 else 0.0


class ResponsivePerson:
    """HumanInput: goes straight while undecided, commits once confident; see the module doc.

    Attributes after `read`: `log_odds` (LEFT vs RIGHT), `p_left`, `side` (None until
    committed), `decided_at` (s, or None).
    """

    name = "responsive"

    def __init__(self, config: ResponsiveConfig | None = None) -> None:
        self.config = config or ResponsiveConfig()
        self.walker = SideWalker(self.config.walk)
        self.log_odds = self.config.bias
        self.side: str | None = None
        self.decided_at: float | None = None
        self._seen: deque[tuple[float, float, float]] = deque()  # t, stick x, stick y
        self._cues: deque[tuple[float, float]] = deque()  # t, cue
        self._t = 0.0

    @property
    def p_left(self) -> float:
        """The person's current P(LEFT)."""
        return _sigmoid(self.log_odds)

    def reset(self, scene: Scene, start: str, rng: np.random.Generator) -> None:
        """Forget the last trial; plan both sides."""
        self.walker.reset(scene, start, rng)
        self.log_odds, self.side, self.decided_at = self.config.bias, None, None
        self._seen.clear()
        self._cues.clear()
        self._t = 0.0

    def _cue(self, obs: Observation) -> float:
        """This tick's evidence for LEFT (> 0) or RIGHT (< 0), before the reaction delay."""
        cfg, w = self.config, self.walker
        x, y = w.stick_xy(obs)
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
        self.log_odds += dt * (cfg.gain * cue - (self.log_odds - cfg.bias) / cfg.memory)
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
    return ResponsivePerson(cfg)
