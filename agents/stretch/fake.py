"""A fake lab around the fake Stretch, to run the real driver and loop without hardware.

`FakeLab` moves a `FakeRobot` (the fake `stretch_body` devices, in `fake_robot`) on a
`VirtualClock`: the base from its wheel speeds, the lift and arm toward their targets, odometry
published at 25 Hz, the wrist's runstop sentry, and a simulated person (any `HumanInput`, by
default `committed:left`) holding the far end of the stick, which pivots freely at the wrist
while its torque is off and is held while it is on. It streams motion capture of both (120 Hz,
1 mm noise) into a `TrackedBodies` source and applies the lasting faults of a `FaultSchedule`.
`RehearsalDriver` is the real `StretchDriver` on a `FakeLab`. The device classes are re-exported
here, so `from agents.stretch.fake import FakeRobot` keeps working.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from agents.geometry import wrap_scalar
from agents.protocols import HumanInput
from agents.stretch.clock import VirtualClock
from agents.stretch.driver import StretchConfig, StretchDriver
from agents.stretch.fake_robot import (
    JOINT_SPEED,
    WHEEL_ACCEL,
    WHEEL_ACCEL_MAX,
    WHEEL_SEPARATION,
    WHEEL_SPEED_MAX,
    FakeBase,
    FakeEndOfArm,
    FakeJoint,
    FakePimu,
    FakeRobot,
    FakeStepper,
    FakeWristYaw,
)
from agents.stretch.faults import FaultSchedule
from agents.stretch.mocap import MocapConfig, TrackedBodies
from agents.types import Observation

if TYPE_CHECKING:
    from scenes.model import Scene

__all__ = [
    "JOINT_SPEED",
    "WHEEL_ACCEL",
    "WHEEL_ACCEL_MAX",
    "WHEEL_SEPARATION",
    "WHEEL_SPEED_MAX",
    "FakeBase",
    "FakeEndOfArm",
    "FakeJoint",
    "FakeLab",
    "FakePimu",
    "FakeRobot",
    "FakeStepper",
    "FakeWristYaw",
    "RehearsalDriver",
]


def _toward(x: float, target: float, step: float) -> float:
    return target if abs(target - x) <= step else x + math.copysign(step, target - x)


class FakeLab:
    """A fake robot, a simulated person and a motion-capture stream on one `VirtualClock`."""

    def __init__(
        self,
        scene: Scene,
        start: str,
        person: HumanInput,
        *,
        seed: int = 0,
        faults: FaultSchedule | None = None,
        clock: VirtualClock | None = None,
        mocap_config: MocapConfig | None = None,
        mocap_hz: float = 120.0,
        noise: float = 0.001,
    ) -> None:
        self.scene, self.person, self.faults = scene, person, faults or FaultSchedule()
        self.clock = clock or VirtualClock()
        self.mocap_config = mocap_config or MocapConfig()
        self.mocap = TrackedBodies(self.clock, self.mocap_config)
        self.rng, self.noise = np.random.default_rng(seed), noise
        self.robot = FakeRobot()
        s = scene.start(start)
        self.pose = np.array(s.tf_map_robot, dtype=float)  # true base pose in the map
        self.odom = np.zeros(3)  # the base's odometry pose (from where it started)
        self.wrist = self.robot.end_of_arm.motors["wrist_yaw"]
        self.wrist.status["pos"] = s.wrist_yaw
        self.wrist.soft_motion_limits["hard"] = list(scene.wrist_yaw_limits)
        self.wrist.soft_motion_limits["current"] = list(scene.wrist_yaw_limits)
        self.hand = self._hand(s.wrist_yaw)
        self.v_hand = np.zeros(2)
        self.heading = s.human_heading if s.human_heading is not None else -math.pi / 2
        self.person.reset(scene, start, np.random.default_rng(seed + 1))
        self.want = np.zeros(2)
        self.t0: float | None = None
        self._t = self.clock.now()
        self._next = {"status": self._t, "sentry": self._t, "mocap": self._t, "person": self._t}
        self._periods = {
            "status": 1 / 25,
            "sentry": 1 / 15,
            "mocap": 1 / mocap_hz,
            "person": 1 / 30,
        }
        self.clock.add_listener(self._advance)

    def robot_factory(self) -> FakeRobot:
        """The `robot_factory` of `StretchDriver`."""
        return self.robot

    def begin(self, t0: float) -> None:
        """Episode time 0 (faults are scheduled from here)."""
        self.t0 = t0

    def episode_time(self) -> float:
        """s since `begin` (negative infinity before)."""
        return -math.inf if self.t0 is None else self.clock.now() - self.t0

    # -- geometry ---------------------------------------------------------------------------
    def _wrist_xy(self) -> np.ndarray:
        x, y, th = self.pose
        wx, wy = self.scene.wrist_xy
        return np.array(
            [x + math.cos(th) * wx - math.sin(th) * wy, y + math.sin(th) * wx + math.cos(th) * wy]
        )

    def _hand(self, yaw: float) -> np.ndarray:
        phi = self.pose[2] + yaw
        return self._wrist_xy() + self.scene.stick_length * np.array(
            [math.sin(phi), -math.cos(phi)]
        )

    def observation(self) -> Observation:
        """The true state as an Observation (for the simulated person)."""
        b = self.robot.base
        v = 0.5 * (b.wheels[0] + b.wheels[1])
        w = (b.wheels[1] - b.wheels[0]) / WHEEL_SEPARATION
        x, y, th = (float(c) for c in self.pose)
        return Observation(
            t=max(self.episode_time(), 0.0),
            tf_map_robot=(x, y, th),
            v_robot=(v, w),
            wrist_yaw=float(self.wrist.status["pos"]),
            tf_map_human=(float(self.hand[0]), float(self.hand[1]), self.heading),
            v_map_human=(float(self.v_hand[0]), float(self.v_hand[1])),
        )

    # -- time -------------------------------------------------------------------------------
    def _due(self, what: str, t: float) -> bool:
        if t + 1e-12 < self._next[what]:
            return False
        self._next[what] = max(self._next[what] + self._periods[what], t)
        return True

    def _advance(self, t: float) -> None:
        dt, self._t = t - self._t, t
        if dt <= 0:
            return
        tau = self.episode_time()
        robot = self.robot
        robot.now = self.wrist.now = t
        if self.faults.active("runstop", tau) or self.faults.active("runstop", tau - dt):
            robot.pimu.status["runstop_event"] = self.faults.active("runstop", tau)
        self._move_robot(dt)
        if self._due("person", t):
            cmd = self.person.read(self.observation())
            self.want = np.array([cmd.vx, cmd.vy])
        self._move_person(dt)
        if self._due("sentry", t):
            self.wrist.sentry(bool(robot.pimu.status["runstop_event"]))
        if self._due("status", t) and not self.faults.active("frozen_odom", tau):
            self._publish_odometry(t)
        if self._due("mocap", t) and not self.faults.active("stale_mocap", tau):
            self._stream(t, flip=self.faults.active("yaw_flip", tau))

    def _move_robot(self, dt: float) -> None:
        b, robot = self.robot.base, self.robot
        target = (0.0, 0.0) if robot.pimu.status["runstop_event"] or robot.stopped else b.target
        b.wheels = (
            _toward(b.wheels[0], target[0], b.accel * dt),
            _toward(b.wheels[1], target[1], b.accel * dt),
        )
        v = 0.5 * (b.wheels[0] + b.wheels[1])
        w = (b.wheels[1] - b.wheels[0]) / WHEEL_SEPARATION
        for pose in (self.pose, self.odom):
            th = pose[2]
            pose[0] += v * dt * math.cos(th + 0.5 * w * dt)
            pose[1] += v * dt * math.sin(th + 0.5 * w * dt)
            pose[2] = wrap_scalar(th + w * dt)
        for joint in (robot.lift, robot.arm):
            old = joint.status["pos"]
            joint.status["pos"] = _toward(old, joint.target, JOINT_SPEED * dt)
            joint.status["vel"] = (joint.status["pos"] - old) / dt

    def _move_person(self, dt: float) -> None:
        wrist = self._wrist_xy()
        before = self.hand.copy()
        if self.wrist.torque_enabled:  # the held wrist turns the stick with the base
            yaw = float(self.wrist.status["pos"])
        else:
            d = self.hand + self.want * dt - wrist
            phi = math.atan2(d[0], -d[1])
            yaw = wrap_scalar(phi - self.pose[2])
            lo, hi = self.scene.wrist_yaw_limits
            if yaw < lo:
                yaw += 2 * math.pi
            if yaw > hi:  # between the two hard stops: rest on the nearer one
                yaw = hi if yaw - hi < lo + 2 * math.pi - yaw else lo
        self.wrist.status["pos"] = yaw
        self.hand = self._hand(yaw)
        self.v_hand = (self.hand - before) / dt
        if float(np.hypot(*self.v_hand)) > 0.05:
            self.heading = math.atan2(self.v_hand[1], self.v_hand[0])

    def _publish_odometry(self, t: float) -> None:
        b, odom = self.robot.base, self.odom
        v = 0.5 * (b.wheels[0] + b.wheels[1])
        w = (b.wheels[1] - b.wheels[0]) / WHEEL_SEPARATION
        b.status.update(
            x=float(odom[0]),
            y=float(odom[1]),
            theta=float(odom[2]) % (2 * math.pi),
            x_vel=v,
            theta_vel=w,
            timestamp_pc=t,
        )
        b.status["pose_time_s"] += self._periods["status"]
        for joint in (self.robot.lift, self.robot.arm):
            joint.status["timestamp_pc"] = t

    def _stream(self, t: float, *, flip: bool) -> None:
        n = self.rng.normal(0.0, self.noise, size=6)
        x, y, th = self.pose
        cfg = self.mocap_config
        self.mocap.ingest(cfg.robot_body, t, x + n[0], y + n[1], th + 0.5 * n[2])
        yaw = self.heading + (math.pi if flip else 0.0)
        self.mocap.ingest(
            cfg.human_body, t, self.hand[0] + n[3], self.hand[1] + n[4], yaw + 0.5 * n[5]
        )


class RehearsalDriver(StretchDriver):
    """The real `StretchDriver` on a `FakeLab` (its robot, clock and motion capture)."""

    def __init__(
        self, lab: FakeLab, config: StretchConfig | None = None, *, dry_run: bool = False
    ) -> None:
        super().__init__(
            lab.mocap,
            config,
            mocap_config=lab.mocap_config,
            robot_factory=lab.robot_factory,
            clock=lab.clock,
            dry_run=dry_run,
        )
        self.lab = lab

    def reset(
        self, scene: Scene, start: str, rng: np.random.Generator
    ) -> tuple[Observation, dict[str, Any]]:
        """Start as on the robot, then start the lab's episode time (for the faults)."""
        obs, info = super().reset(scene, start, rng)
        self.lab.begin(self.clock.now())
        return obs, info
