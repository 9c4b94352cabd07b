"""What one tick of the world means: its outcome, its events and its ground truth.

`WorldOutcomes` is the bookkeeping half of `sandbox.world.World` (a base class; it holds no
state of its own and needs no pymunk). It reads the plain floats that `World._read` caches at the
end of every tick, SI units, map frame, y up: positions in m, angles in rad, velocities in m/s
and rad/s, forces in N. The stick's angle is theta_base + wrist yaw, unwrapped (the wrist's
RotaryLimitJoint reads it so); `truth()` wraps it to [-pi, pi).

Outcomes (see `World.outcome`): `collision` (the stick, the robot or the person touches an
obstacle or a wall; the cause names which), `dropped` (a grasp stretched past `drop_stretch`),
`out_of_bounds` (an end of the stick's centre line outside the workspace; the stick is a segment,
so its ends are its extreme points), `goal` (see below). Contacts are caught in every physics
step and stamped with that step's time; the other three are checked at the end of each tick and
stamped with the tick's time. When several happen in one tick the precedence is collision >
dropped > out_of_bounds > goal: a failure in the same tick as the stick first reaches the goal
is a failure (method.md §6), and a contact is usually why a grasp gives way.

The goal, as the study judged it. A trial succeeds when any part of the stick reaches the goal
region (its centre line within the scene's `goal_radius` of the goal point; the lab's 0.40 m
holds every stick pose of a Stretch stopped by the release's own rule, base within 0.1 m of the
goal, since the wrist is 0.30 m from the base), and, as in the study, where the robot's stop at
the goal ended the trial and the released analysis timed the trial to that end, the trial ends
when the robot has come to rest after the stick reached the region (base speed below
`WorldConfig.rest_speed` and yaw rate below `rest_omega`): the completion time is that stop.
The stop is judged from the base's motion, not from a controller's own declaration, so a robot
without a stop rule (teleoperation, a baseline) is judged alike. A team that carries the stick
on out of the region before the robot stops, or a robot that has not stopped `goal_wait` s
after the stick reached the region, ends the trial then (as an experimenter would); so does a
contact or the stick leaving the workspace after the stick reached the region, which no longer
makes the trial a failure (the object had reached the goal; in the study the experimenter ended
the trial there). The outcome's cause names the rule that ended the trial. `goal_wait = 0` is
the rule of recordings made before this one: the trial ends, a success, in the tick the stick
first reaches the region (no `goal_region` event); `check` applies it to them.

Events (see `World.drain_events`): `contact` when the robot touches the person (stamped with the
physics step), `wrist_limit` when the wrist yaw reaches a stop (stamped with the tick),
`goal_region` when the stick first reaches the goal region (stamped with the tick).
"""

from __future__ import annotations

import math

from agents.geometry import TWO_PI, segment_distance
from agents.types import Event, Outcome
from sandbox.world_config import WorldConfig
from scenes.model import Scene

__all__ = ["WorldOutcomes"]


class WorldOutcomes:
    """Outcome, events and truth of the tick `World._read` cached (a base class of `World`)."""

    # set by World: the trial, its clock and its records
    config: WorldConfig
    scene: Scene
    t: float
    outcome: Outcome | None
    _at_limit: str  # the stop the wrist was at after the last tick, "" for none
    # set by _prepare_outcomes
    _near_stops: tuple[float, float]  # rad, wrist yaws counted as at the lower, upper stop
    _bounds: tuple[float, float, float, float]  # m, the workspace's x_min, x_max, y_min, y_max
    _goal_reach: float  # m, farthest the stick's centre can be from the goal at the goal
    _events: list[Event]
    _contacts: list[tuple[float, str, str]]  # (physics-step time s, who, what was touched)
    _reached: tuple[float, float] | None  # (time s, distance m) the stick reached the goal region
    # set by World._read at the end of every tick (see the module docstring for units)
    robot_xy: tuple[float, float]
    robot_th: float
    robot_v: tuple[float, float]
    robot_omega: float
    stick_xy: tuple[float, float]
    stick_th: float
    wrist_end: tuple[float, float]
    hand_end: tuple[float, float]
    person_xy: tuple[float, float]
    person_v: tuple[float, float]
    heading: float
    wheels: tuple[float, float]
    wrist_stretch: float
    hand_stretch: float
    wrist_force: float
    hand_force: float
    robot_drive_force: float
    person_drive_force: float

    @property
    def wrist_yaw(self) -> float:
        """Wrist yaw, rad: the stick's angle relative to the base, within the joint limits."""
        return self.stick_th - self.robot_th

    def _prepare_outcomes(self) -> None:
        """Constants of the end-of-tick checks, from the scene and the config (call once)."""
        sc = self.scene
        lo, hi = sc.wrist_yaw_limits
        self._near_stops = (lo + 1e-3, hi - 1e-3)  # rad, within 1 mrad of a stop
        ws = sc.workspace
        self._bounds = (ws.x_min, ws.x_max, ws.y_min, ws.y_max)
        # no point of the stick is farther than half its length from its centre: a centre
        # farther than this from the goal (1 um to spare for rounding) cannot be the goal
        self._goal_reach = sc.goal_radius + 0.5 * sc.stick_length + 1e-6  # m

    def _wrist_at_limit(self) -> str:
        """Which stop the wrist yaw is within 1 mrad of: "lower", "upper" or "" for neither."""
        yaw, (lo, hi) = self.stick_th - self.robot_th, self._near_stops
        return "lower" if yaw <= lo else "upper" if yaw >= hi else ""

    def _close_tick(self) -> None:
        """End-of-tick bookkeeping: a `wrist_limit` event on reaching a stop, then the outcome."""
        yaw, (lo, hi) = self.stick_th - self.robot_th, self._near_stops
        at_limit = "lower" if yaw <= lo else "upper" if yaw >= hi else ""
        if at_limit and not self._at_limit:
            self._events.append(
                Event(self.t, "wrist_limit", f"the wrist reached its {at_limit} limit")
            )
        self._at_limit = at_limit
        if self.outcome is None:
            self.outcome = self._decide()

    def _decide(self) -> Outcome | None:
        failure = self._failure()
        if self._reached is None:
            if failure is not None:
                return failure
            d = self._reach_goal()
            if d is None:
                return None
            if self.config.goal_wait == 0.0:  # the trial ends as the stick reaches the region
                return Outcome("goal", f"the stick came within {d:.3f} m of the goal", self.t)
        return self._judge_goal(failure)

    def _failure(self) -> Outcome | None:
        """A collision, a dropped stick or the stick out of the workspace this tick, or None."""
        if self._contacts:
            t, who, name = self._contacts[0]
            return Outcome("collision", f"{who} touched {name}", t)
        cfg, sc = self.config, self.scene
        drop, (x0, x1, y0, y1) = cfg.drop_stretch, self._bounds
        (ax, ay), (bx, by) = self.wrist_end, self.hand_end
        if (  # the usual tick: nothing dropped, both ends inside
            self.wrist_stretch <= drop
            and self.hand_stretch <= drop
            and x0 <= ax <= x1
            and y0 <= ay <= y1
            and x0 <= bx <= x1
            and y0 <= by <= y1
        ):
            return None
        for label, stretch in (("wrist", self.wrist_stretch), ("hand", self.hand_stretch)):
            if stretch > cfg.drop_stretch:
                return Outcome(
                    "dropped",
                    f"the {label} grasp stretched {stretch:.3f} m "
                    f"(> drop_stretch {cfg.drop_stretch:g} m)",
                    self.t,
                )
        ws = sc.workspace
        for label, (x, y) in (("wrist", self.wrist_end), ("hand", self.hand_end)):
            if not ws.contains(x, y):
                return Outcome(
                    "out_of_bounds",
                    f"the stick's {label} end left the workspace at ({x:.2f}, {y:.2f})",
                    self.t,
                )
        return None

    def _goal_distance(self) -> float:
        (ax, ay), (bx, by), (gx, gy) = self.wrist_end, self.hand_end, self.scene.goal
        return segment_distance(ax, ay, bx, by, gx, gy)

    def _reach_goal(self) -> float | None:
        """How near the stick is to the goal (m) if it is in the goal region now, else None;
        records the `goal_region` event."""
        (gx, gy), (sx, sy), reach = self.scene.goal, self.stick_xy, self._goal_reach
        if (sx - gx) * (sx - gx) + (sy - gy) * (sy - gy) > reach * reach:
            return None  # the stick's centre is too far for any part of it to be in the region
        d, r = self._goal_distance(), self.scene.goal_radius
        if d > r:
            return None
        self._reached = (self.t, d)
        if self.config.goal_wait > 0.0:  # at 0 the outcome itself marks it
            cause = f"the stick came within {d:.3f} m of the goal (goal region: within {r:g} m)"
            self._events.append(Event(self.t, "goal_region", cause))
        return d

    def _judge_goal(self, failure: Outcome | None) -> Outcome | None:
        """The `goal` outcome, the stick having reached the goal region: at the robot's stop,
        the stick carried out of the region, `goal_wait` later, or at what would have ended
        the trial as a failure (see the module docstring)."""
        assert self._reached is not None
        cfg, sc = self.config, self.scene
        t0, d0 = self._reached
        region = (
            f"the stick within {sc.goal_radius:.2f} m of the goal (goal region; {d0:.3f} m "
            f"at {t0:.2f} s)"
        )
        end = ""
        vx, vy = self.robot_v
        if failure is not None:
            end = f"; then {failure.cause} ({failure.kind} after the goal: the trial was over)"
        elif math.hypot(vx, vy) < cfg.rest_speed and abs(self.robot_omega) < cfg.rest_omega:
            end = ", then the robot stopped (robot at rest)"
        elif self._goal_distance() > sc.goal_radius:
            end = "; the team carried it on out of the region"
        elif self.t - t0 >= cfg.goal_wait - 1e-9:
            end = f"; the robot had not stopped {cfg.goal_wait:g} s later (goal_wait)"
        if not end:
            return None
        return Outcome("goal", region + end, failure.t if failure is not None else self.t)

    @property
    def has_events(self) -> bool:
        """True when `drain_events` has something to return."""
        return bool(self._events)

    def drain_events(self) -> list[Event]:
        """Events since the last call (contacts between robot and person, wrist limits)."""
        out, self._events = self._events, []
        return out

    def truth(self) -> dict[str, tuple[float, ...] | float]:
        """Ground truth of this tick for analysis and drawing (agents never see it).

        Keys: `stick` centre pose (x m, y m, theta rad); `stick_ends` (wrist x, y, hand x, y) m;
        `robot`, `human` true poses; `robot_twist` (v m/s, omega rad/s); `human_v` (vx, vy) m/s;
        `grasp_force` (wrist, hand) N, impulse / dt of the last physics step; `grasp_stretch`
        (wrist, hand) m; `wheels` (left, right) m/s; `drive_force` (robot, person) N, what each
        drive pushed with.
        """
        (x, y), (vx, vy), th = self.robot_xy, self.robot_v, self.robot_th
        (sx, sy), (px, py), pi = self.stick_xy, self.person_xy, math.pi
        return {  # angles wrapped as agents.geometry.wrap_scalar does
            "stick": (sx, sy, (self.stick_th + pi) % TWO_PI - pi),
            "stick_ends": self.wrist_end + self.hand_end,
            "robot": (x, y, (th + pi) % TWO_PI - pi),
            "robot_twist": (vx * math.cos(th) + vy * math.sin(th), self.robot_omega),
            "human": (px, py, self.heading),
            "human_v": self.person_v,
            "grasp_force": (self.wrist_force, self.hand_force),
            "grasp_stretch": (self.wrist_stretch, self.hand_stretch),
            "wheels": self.wheels,
            "drive_force": (self.robot_drive_force, self.person_drive_force),
        }
