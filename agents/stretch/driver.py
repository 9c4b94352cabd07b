"""StretchDriver: the real Hello Robot Stretch behind the same `Driver` protocol as the simulator.

`stretch_body` (the `[robot]` extra) is imported only when a real robot is built, so the rest of
the project imports without it. One `step(cmd)` is one tick at `tick_hz` (15 Hz) on a monotonic
clock — the one place in the project that waits on real time:

    send base.set_velocity(v, omega) + push_command()  →  wait for the tick time  →
    read odometry, wrist yaw, runstop and motion capture  →  the next Observation

`reset` starts the robot, failing with a one-line message when stretch_body cannot be imported
or the robot is not configured (`agents.stretch.body_import`), when `startup()` returns False, a
device is not valid, the robot is not homed or, unless in a dry run, its runstop is engaged
(stretch_body reports those by return values, not by raising; the checks and the waits below
live in `agents.stretch.startup`). It then disables the wrist yaw torque so the stick swings
freely, refuses a scene whose `robot.wrist_yaw_limits` differ from the robot's calibrated yaw
stops by more than `wrist_stops_tolerance` (naming the Stretch model whose values to set when
the robot's are a known model's), moves the lift and the arm once to the scene's carrying
height and extension (then they hold), and waits for motion capture. The wrist torque is
disabled again after every runstop release, for `torque_settle` seconds, because
stretch_body's runstop sentry re-enables it. `close()` stops the base and calls
`robot.stop()`; the runner calls it on every ending, including exceptions and Ctrl-C
(stretch_body's own SIGINT handler is replaced by the previous one so Ctrl-C stays a
KeyboardInterrupt). With `dry_run` nothing is actuated: the agent's commands are computed and
recorded, the base, lift and arm never move (the wrist is still made free).

Observations: base pose from motion capture (the robot's rigid body, offset by
`tf_base_marker`), odometry velocity from `base.status` (x_vel, theta_vel), wrist yaw from the
joint, the person from motion capture; `odom_age` is the time since `base.status` last
changed, `mocap_age` the older of the two bodies' receive ages. The driver ends a trial as
`goal` or `out_of_bounds` when fresh motion capture shows the stick there.
"""

from __future__ import annotations

import logging
import math
import sys
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from agents.geometry import compose, inverse, segment_distance, stick_pose_scalar
from agents.stretch.body_import import captured_output, load_stretch_robot
from agents.stretch.clock import Clock, MonotonicClock
from agents.stretch.mocap import MocapConfig, MocapError, PoseSource
from agents.stretch.startup import (
    StretchError,
    check_runstop,
    check_wrist_stops,
    move_arm,
    preflight,
    robot_model,
    start_robot,
    wait_for_bodies,
    wrist_yaw_stops,
)
from agents.types import Event, HumanCommand, Observation, Outcome, RobotCommand

if TYPE_CHECKING:
    from scenes.model import Scene

log = logging.getLogger(__name__)

__all__ = ["StretchConfig", "StretchDriver", "StretchError", "load_stretch_robot"]


@dataclass(frozen=True, slots=True)
class StretchConfig:
    """Robot settings (section `stretch`).

    Attributes:
        tick_hz: loop rate, Hz (tick = control on the robot).
        base_accel: acceleration passed to base.set_velocity, m/s^2 (0 = stretch_body's profile).
        move_timeout: time allowed to reach the carrying height and extension, s.
        position_tolerance: lift/arm position accepted as reached, m.
        wrist_yaw_sign, wrist_yaw_offset: obs.wrist_yaw = sign * joint + offset (rad).
        torque_settle: after a runstop release the wrist torque is re-disabled for this long, s.
        wrist_stops_tolerance: most the robot's wrist yaw stops may differ from the scene's
            `robot.wrist_yaw_limits` before `reset` refuses the scene, rad.
        tf_base_marker: the robot's rigid body in the base frame, (m, m, rad).
        end_on_goal: end the trial when fresh motion capture puts the stick at the goal or out
            of the workspace.
    """

    tick_hz: float = 15.0  # Hz
    base_accel: float = 0.0  # m/s^2
    move_timeout: float = 20.0  # s
    position_tolerance: float = 0.01  # m
    wrist_yaw_sign: float = 1.0
    wrist_yaw_offset: float = 0.0  # rad
    torque_settle: float = 1.0  # s
    wrist_stops_tolerance: float = 0.035  # rad, 2 deg
    tf_base_marker: tuple[float, float, float] = (0.0, 0.0, 0.0)  # m, m, rad
    end_on_goal: bool = True

    def __post_init__(self) -> None:
        if not (math.isfinite(self.tick_hz) and self.tick_hz > 0):
            raise ValueError(f"tick_hz: expected a positive rate in Hz, got {self.tick_hz}")
        if self.wrist_yaw_sign not in (1.0, -1.0):
            raise ValueError(f"wrist_yaw_sign: expected 1 or -1, got {self.wrist_yaw_sign}")
        positive = ("move_timeout", "position_tolerance", "torque_settle", "wrist_stops_tolerance")
        for name in positive:
            if not getattr(self, name) > 0:
                raise ValueError(f"{name}: expected a positive number, got {getattr(self, name)}")
        if self.base_accel < 0:
            raise ValueError(f"base_accel: expected >= 0 m/s^2, got {self.base_accel}")


class StretchDriver:
    """The Stretch as a `Driver` (see the module docstring).

    Args:
        mocap: the pose source with the robot's and the person's rigid bodies.
        config: robot settings. mocap_config: body names and the start timeout.
        robot_factory: builds the stretch_body Robot (a fake one in tests and rehearsals).
        clock: paces the ticks and stamps the data (MonotonicClock by default).
        dry_run: compute and record commands without moving the robot.
    """

    def __init__(
        self,
        mocap: PoseSource,
        config: StretchConfig | None = None,
        *,
        mocap_config: MocapConfig | None = None,
        robot_factory: Callable[[], Any] = load_stretch_robot,
        clock: Clock | None = None,
        dry_run: bool = False,
    ) -> None:
        self.mocap, self.config = mocap, config or StretchConfig()
        self.mocap_config = mocap_config or MocapConfig()
        self.robot_factory, self.dry_run = robot_factory, dry_run
        self.clock = clock or MonotonicClock()
        self.tick_hz = self.config.tick_hz
        self.dt = 1.0 / self.tick_hz
        self.robot: Any = None
        self.wrist: Any = None
        self.scene: Scene | None = None
        self._i, self._next = 0, 0.0
        self._odom_key: tuple[float, ...] = ()
        self._odom_t = 0.0
        self._runstop = False
        self._settle_until = -math.inf
        self._flips: dict[str, int] = {}
        self._tf_marker_base = inverse(np.array(self.config.tf_base_marker))

    # -- Driver -----------------------------------------------------------------------------
    def reset(
        self, scene: Scene, start: str, rng: np.random.Generator
    ) -> tuple[Observation, dict[str, Any]]:
        """Start the robot and motion capture, bring the arm to the carrying pose, observe."""
        self.scene = scene
        try:
            if self.robot is None:
                self._start_robot()
            cfg = self.config
            stops = wrist_yaw_stops(self.wrist, cfg.wrist_yaw_sign, cfg.wrist_yaw_offset)
            stops_event = check_wrist_stops(
                stops, scene, cfg.wrist_stops_tolerance, robot_model(self.robot)
            )
            self.wrist.disable_torque()
            if not self.dry_run:
                move_arm(
                    self.robot,
                    self.clock,
                    scene.lift_height,
                    scene.arm_extension,
                    tolerance=cfg.position_tolerance,
                    timeout=cfg.move_timeout,
                )
            self.mocap.start()
            wait_for_bodies(self.mocap, self.mocap_config, self.clock)
        except BaseException:
            self.close()
            raise
        now = self.clock.now()
        self._i, self._next, self._odom_key, self._odom_t = 0, now + self.dt, (), now
        self._runstop = bool(self.robot.pimu.status["runstop_event"])
        obs = self._observe()
        events = self._start_events(scene, start, obs)
        if stops_event[0] == "wrist_stops_unknown":
            log.warning(stops_event[1])
        events.append(Event(0.0, *stops_event))
        return obs, self._info(obs, events, None)

    def step(self, cmd: RobotCommand) -> tuple[Observation, dict[str, Any]]:
        """Send `cmd`, wait for the next tick, observe."""
        if self.robot is None:
            raise RuntimeError("StretchDriver.step() before reset() or after close()")
        events: list[Event] = []
        if not self.dry_run:
            accel = self.config.base_accel or None
            self.robot.base.set_velocity(cmd.v, cmd.omega, a=accel)
            self.robot.push_command()
        late = self.clock.now() - self._next
        if late > self.dt:
            events.append(Event(self._i * self.dt, "tick_late", f"{1e3 * late:.0f} ms behind"))
            self._next = self.clock.now()
        self.clock.sleep_until(self._next)
        self._next += self.dt
        self._i += 1
        self._watch_runstop(events)
        obs = self._observe()
        self._watch_flips(events)
        return obs, self._info(obs, events, self._judge(obs))

    def close(self) -> None:
        """Stop the base and release the robot and motion capture. Safe to call twice."""
        robot, self.robot = self.robot, None
        if robot is not None:
            try:
                robot.base.set_velocity(0.0, 0.0)
                robot.push_command()
            except Exception:
                log.exception("stopping the base failed")
            try:
                robot.stop()
            except Exception:
                log.exception("robot.stop() failed")
        try:
            self.mocap.close()
        except Exception:
            log.exception("closing motion capture failed")

    def __enter__(self) -> StretchDriver:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- start ------------------------------------------------------------------------------
    def _start_robot(self) -> None:
        robot = self.robot_factory()
        # stretch_body's lines while it starts, and while it stops again when a check fails,
        # go to the error's detail; after a good start they are passed on to stderr
        with captured_output() as out:
            try:
                started = start_robot(robot)
                self.robot = robot  # from here on close() releases it
                self.wrist = preflight(robot, started, out.getvalue())
                if not self.dry_run:
                    check_runstop(robot)
            except BaseException as exc:
                self.close()
                if isinstance(exc, StretchError):
                    exc.detail = out.getvalue()
                raise
        sys.stderr.write(out.getvalue())

    def _start_events(self, scene: Scene, start: str, obs: Observation) -> list[Event]:
        try:
            sx, sy, _ = scene.start(start).tf_map_robot
        except KeyError:
            return []
        off = math.hypot(obs.tf_map_robot[0] - sx, obs.tf_map_robot[1] - sy)
        if off > 0.3:
            return [Event(0.0, "start_offset", f"robot {off:.2f} m from the {start!r} start")]
        return []

    # -- ticks ------------------------------------------------------------------------------
    def _watch_runstop(self, events: list[Event]) -> None:
        t, now = self._i * self.dt, self.clock.now()
        runstop = bool(self.robot.pimu.status["runstop_event"])
        if runstop and not self._runstop:
            events.append(Event(t, "runstop", "runstop pressed"))
        elif self._runstop and not runstop:
            events.append(Event(t, "runstop_released", "wrist torque disabled again"))
            self._settle_until = now + self.config.torque_settle
        self._runstop = runstop
        if now <= self._settle_until:
            self.wrist.disable_torque()

    def _watch_flips(self, events: list[Event]) -> None:
        for name in (self.mocap_config.robot_body, self.mocap_config.human_body):
            pose = self.mocap.pose(name)
            flips = pose.flips if pose is not None else 0
            if flips != self._flips.get(name, flips):
                text = f"{name}: a yaw jump of about pi taken as a flip ({flips} so far)"
                events.append(Event(self._i * self.dt, "yaw_flip", text))
            self._flips[name] = flips

    def _observe(self) -> Observation:
        now, cfg = self.clock.now(), self.mocap_config
        st = self.robot.base.status
        key = (st["pose_time_s"], st["x"], st["y"], st["theta"], st["x_vel"], st["theta_vel"])
        if key != self._odom_key:
            self._odom_key, self._odom_t = key, now
        rp, hp = self.mocap.pose(cfg.robot_body), self.mocap.pose(cfg.human_body)
        if rp is None or hp is None:
            raise MocapError("motion capture lost a body it had seen")
        tf = compose(np.array([rp.x, rp.y, rp.yaw]), self._tf_marker_base)
        wrist = self.config.wrist_yaw_sign * float(self.wrist.status["pos"])
        return Observation(
            t=self._i * self.dt,
            tf_map_robot=(float(tf[0]), float(tf[1]), float(tf[2])),
            v_robot=(float(st["x_vel"]), float(st["theta_vel"])),
            wrist_yaw=wrist + self.config.wrist_yaw_offset,
            tf_map_human=(hp.x, hp.y, hp.yaw),
            v_map_human=(hp.vx, hp.vy),
            odom_age=now - self._odom_t,
            mocap_age=max(now - rp.t_recv, now - hp.t_recv),
        )

    def _judge(self, obs: Observation) -> Outcome | None:
        scene = self.scene
        if scene is None or not self.config.end_on_goal or obs.mocap_age > 0.2:
            return None
        ox, oy, oth = stick_pose_scalar(
            obs.tf_map_robot, scene.wrist_xy, obs.wrist_yaw, scene.stick_length
        )
        half = 0.5 * scene.stick_length
        a = (ox - half * math.sin(oth), oy + half * math.cos(oth))
        b = (ox + half * math.sin(oth), oy - half * math.cos(oth))
        if segment_distance(a[0], a[1], b[0], b[1], *scene.goal) <= scene.goal_radius:
            return Outcome("goal", "the stick reached the goal (motion capture)", obs.t)
        if not (scene.workspace.contains(*a) and scene.workspace.contains(*b)):
            return Outcome("out_of_bounds", "the stick left the workspace (motion capture)", obs.t)
        return None

    def _info(
        self, obs: Observation, events: list[Event], outcome: Outcome | None
    ) -> dict[str, Any]:
        st = self.robot.base.status
        truth = {
            "odom_x": float(st["x"]),
            "odom_y": float(st["y"]),
            "odom_theta": float(st["theta"]),
            "lift": float(self.robot.lift.status["pos"]),
            "arm": float(self.robot.arm.status["pos"]),
            "runstop": int(self._runstop),
        }
        return {
            "truth": truth,
            "events": events,
            "outcome": outcome,
            "human_cmd": HumanCommand(*obs.v_map_human),
            "runstop": self._runstop,
        }
