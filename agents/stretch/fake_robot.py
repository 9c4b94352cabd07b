"""The fake `stretch_body` devices: a `FakeRobot` to run the real driver without hardware.

`FakeRobot` has the parts of `stretch_body.robot.Robot` that `StretchDriver` uses, with the same
method signatures (recorded from stretch_body 0.7.31 in tests/data and checked by the tests):
queued commands sent by `push_command`, per-wheel speed clipping and an acceleration profile as
in `Base.set_velocity`, odometry fields in `base.status`, `hw_valid` flags, the runstop in
`pimu.status`, and the wrist-yaw runstop sentry that re-enables the torque on release.

These are state holders only: nothing here moves with time. `agents.stretch.fake.FakeLab`
integrates the wheels and joints, publishes odometry at 25 Hz and runs the sentry.
"""

from __future__ import annotations

from typing import Any

from scenes.model import STRETCH_WRIST_YAW_LIMITS

WHEEL_SEPARATION = 0.3153  # m
WHEEL_SPEED_MAX = 0.3  # m/s, stretch_body base motion.max.vel_m
WHEEL_ACCEL = 0.12  # m/s^2, base motion.default.accel_m
WHEEL_ACCEL_MAX = 0.3  # m/s^2, base motion.max.accel_m
JOINT_SPEED = 0.15  # m/s, lift and arm


class FakeStepper:
    """A stepper board: `hw_valid` and a status."""

    def __init__(self) -> None:
        self.hw_valid = False
        self.status: dict[str, Any] = {"pos": 0.0, "vel": 0.0, "pos_calibrated": True}


class FakeBase:
    """`stretch_body.base.Base`: `set_velocity` queues wheel speeds; odometry in `status`."""

    def __init__(self) -> None:
        self.left_wheel, self.right_wheel = FakeStepper(), FakeStepper()
        self.status: dict[str, Any] = {
            "timestamp_pc": 0.0,
            "x": 0.0,
            "y": 0.0,
            "theta": 0.0,
            "x_vel": 0.0,
            "y_vel": 0.0,
            "theta_vel": 0.0,
            "pose_time_s": 0.0,
        }
        self.pending: tuple[float, float, float] | None = None
        self.target = (0.0, 0.0)  # wheel speeds (left, right), m/s
        self.wheels = (0.0, 0.0)
        self.accel = WHEEL_ACCEL

    def set_velocity(
        self,
        v_m: float,
        w_r: float,
        a: float | None = None,
        stiffness: float | None = None,
        contact_thresh_N: float | None = None,
        contact_thresh: float | None = None,
    ) -> None:
        """Queue (v m/s, w rad/s); each wheel is clipped to 0.3 m/s on its own."""
        a = WHEEL_ACCEL if a is None else min(abs(a), WHEEL_ACCEL_MAX)
        wl = v_m - 0.5 * w_r * WHEEL_SEPARATION
        wr = v_m + 0.5 * w_r * WHEEL_SEPARATION
        clip = WHEEL_SPEED_MAX
        self.pending = (max(-clip, min(clip, wl)), max(-clip, min(clip, wr)), a)


class FakeJoint:
    """`stretch_body.prismatic_joint.PrismaticJoint` (lift or arm)."""

    def __init__(self, pos: float) -> None:
        self.motor = FakeStepper()
        self.status: dict[str, Any] = {
            "timestamp_pc": 0.0,
            "pos": pos,
            "vel": 0.0,
            "motor": self.motor.status,
        }
        self.pending: float | None = None
        self.target = pos

    def move_to(
        self,
        x_m: float,
        v_m: float | None = None,
        a_m: float | None = None,
        stiffness: float | None = None,
        contact_thresh_pos_N: float | None = None,
        contact_thresh_neg_N: float | None = None,
        req_calibration: bool = True,
        contact_thresh_pos: float | None = None,
        contact_thresh_neg: float | None = None,
    ) -> None:
        """Queue an absolute position, m."""
        self.pending = float(x_m)


class FakeWristYaw:
    """`stretch_body.dynamixel_hello_XL430.DynamixelHelloXL430` as the wrist yaw joint, with
    stretch_body's calibrated limits in `soft_motion_limits` (rad; the scene's default stops
    until `FakeLab` sets its scene's)."""

    def __init__(self, pos: float) -> None:
        self.hw_valid = False
        self.status: dict[str, Any] = {"pos": pos, "vel": 0.0}
        lo, hi = STRETCH_WRIST_YAW_LIMITS
        self.soft_motion_limits: dict[str, list[float | None]] = {
            "collision": [None, None],
            "user": [None, None],
            "hard": [lo, hi],
            "current": [lo, hi],
        }
        self.torque_enabled = True
        self.was_runstopped = False
        self.torque_log: list[tuple[float, bool]] = []
        self.now = 0.0

    def enable_torque(self) -> None:
        """The servo holds its position."""
        self.torque_enabled = True
        self.torque_log.append((self.now, True))

    def disable_torque(self) -> None:
        """The servo turns freely."""
        self.torque_enabled = False
        self.torque_log.append((self.now, False))

    def sentry(self, runstopped: bool) -> None:
        """stretch_body's runstop sentry: torque off on press, back on at release."""
        if runstopped != self.was_runstopped:
            if runstopped:
                self.disable_torque()
            else:
                self.enable_torque()
        self.was_runstopped = runstopped


class FakeEndOfArm:
    """`stretch_body.end_of_arm.EndOfArm` with a wrist yaw joint."""

    def __init__(self, yaw: float) -> None:
        self.hw_valid = False
        self.motors: dict[str, FakeWristYaw] = {"wrist_yaw": FakeWristYaw(yaw)}
        self.joints = list(self.motors)
        self.status: dict[str, Any] = {"wrist_yaw": self.motors["wrist_yaw"].status}

    def get_joint(self, joint_name: str) -> FakeWristYaw | None:
        """The joint called `joint_name`, or None."""
        return self.motors.get(joint_name)


class FakePimu:
    """`stretch_body.pimu.PimuBase`: the runstop."""

    def __init__(self) -> None:
        self.hw_valid = False
        self.status: dict[str, Any] = {"runstop_event": False}
        self.pending: bool | None = None

    def runstop_event_trigger(self) -> None:
        """Press the runstop (sent with push_command)."""
        self.pending = True

    def runstop_event_reset(self) -> None:
        """Release the runstop (sent with push_command)."""
        self.pending = False


class FakeRobot:
    """`stretch_body.robot.Robot`; `broken` names devices whose startup fails."""

    def __init__(self) -> None:
        self.pimu, self.base = FakePimu(), FakeBase()
        self.lift, self.arm = FakeJoint(0.3), FakeJoint(0.0)
        self.end_of_arm = FakeEndOfArm(0.0)
        self.status = {
            "pimu": self.pimu.status,
            "base": self.base.status,
            "lift": self.lift.status,
            "arm": self.arm.status,
            "end_of_arm": self.end_of_arm.status,
        }
        # stretch_body's merged parameters (Device.robot_params); only the model's name here
        self.robot_params: dict[str, Any] = {"robot": {"model_name": "RE2V0"}}
        self.broken: set[str] = set()
        self.startup_ok, self.homed = True, True
        self.started = self.stopped = False
        self.pushed: list[tuple[float, float, float]] = []  # (t, left, right) wheel commands
        self.now = 0.0

    def _devices(self) -> dict[str, Any]:
        return {
            "pimu": self.pimu,
            "left_wheel": self.base.left_wheel,
            "right_wheel": self.base.right_wheel,
            "lift": self.lift.motor,
            "arm": self.arm.motor,
            "end_of_arm": self.end_of_arm,
            "wrist_yaw": self.end_of_arm.motors["wrist_yaw"],
        }

    def startup(
        self,
        start_non_dxl_thread: bool = True,
        start_dxl_thread: bool = True,
        start_sys_mon_thread: bool = True,
    ) -> bool:
        """Mark every device valid but the broken ones; False when one failed."""
        self.started = True
        for name, dev in self._devices().items():
            dev.hw_valid = name not in self.broken
        return self.startup_ok and not self.broken

    def stop(self) -> None:
        """Stop the wheels and release the devices."""
        self.stopped = True
        self.base.target = self.base.wheels = (0.0, 0.0)
        for dev in self._devices().values():
            dev.hw_valid = False

    def push_command(self) -> None:
        """Send the queued commands (ignored by the wheels while runstopped)."""
        b = self.base
        if b.pending is not None:
            if not self.pimu.status["runstop_event"]:
                b.target, b.accel = (b.pending[0], b.pending[1]), b.pending[2]
            self.pushed.append((self.now, b.pending[0], b.pending[1]))
            b.pending = None
        for joint in (self.lift, self.arm):
            if joint.pending is not None:
                joint.target, joint.pending = joint.pending, None
        if self.pimu.pending is not None:
            self.pimu.status["runstop_event"], self.pimu.pending = self.pimu.pending, None

    def is_homed(self) -> bool:
        """True unless told otherwise."""
        return self.homed
