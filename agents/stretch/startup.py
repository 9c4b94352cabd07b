"""Bringing the Stretch up for a trial: startup, preflight checks, carrying pose, motion capture.

stretch_body reports most start failures by return values, not by raising: `Robot.startup()`
returns False, a device's `hw_valid` is False, `is_homed()` is False. These functions turn each
into a `StretchError` that says what to run or check; `StretchDriver.reset` calls them in order:

    load_stretch_robot()  →  start_robot(robot)  →  preflight(robot, started)  →
    check_wrist_stops(...)  →  move_arm(robot, clock, lift, arm)  →
    wait_for_bodies(mocap, config, clock)

`load_stretch_robot` is the one place that imports `stretch_body` (the `[robot]` extra), so the
rest of the project imports without it. `start_robot` puts back the SIGINT handler that
stretch_body replaces, so Ctrl-C stays a KeyboardInterrupt. Waits use the driver's `Clock`.
"""

from __future__ import annotations

import math
import signal
import threading
from typing import TYPE_CHECKING, Any

from agents.stretch.clock import Clock
from agents.stretch.mocap import MocapConfig, MocapError, PoseSource

if TYPE_CHECKING:
    from scenes.model import Scene


class StretchError(RuntimeError):
    """The robot cannot be used (not installed, startup failed, a device not valid, not homed)."""


def load_stretch_robot() -> Any:
    """A `stretch_body.robot.Robot`, imported here and nowhere else."""
    try:
        from stretch_body.robot import Robot
    except ImportError as exc:
        raise StretchError(
            f"stretch_body is not installed ({exc}); on the robot: pip install -e '.[robot]'"
        ) from None
    return Robot()


def start_robot(robot: Any) -> bool:
    """`robot.startup()`, keeping the SIGINT handler in place; True when it started."""
    main = threading.current_thread() is threading.main_thread()
    previous = signal.getsignal(signal.SIGINT) if main else None
    try:
        ok = robot.startup()
    finally:
        if main:  # stretch_body installs a handler that raises its own exception
            signal.signal(signal.SIGINT, previous)
    return bool(ok)


def preflight(robot: Any, started: bool) -> Any:
    """The wrist yaw joint of a started robot; StretchError if it cannot be used.

    Args:
        robot: the stretch_body Robot after `start_robot`.
        started: what `start_robot` returned.
    """
    if not started:
        raise StretchError(
            "stretch_body: Robot.startup() returned False; check that the robot is powered, "
            "that no other process holds it (stretch_free_robot_process.py) and the "
            "messages above"
        )
    wrist = robot.end_of_arm.get_joint("wrist_yaw")
    if wrist is None:
        raise StretchError("stretch_body: the end-of-arm tool has no wrist_yaw joint")
    devices = {
        "pimu": robot.pimu,
        "base left wheel": robot.base.left_wheel,
        "base right wheel": robot.base.right_wheel,
        "lift": robot.lift.motor,
        "arm": robot.arm.motor,
        "end of arm": robot.end_of_arm,
        "wrist yaw": wrist,
    }
    invalid = [name for name, dev in devices.items() if not dev.hw_valid]
    if invalid:
        raise StretchError(
            f"stretch_body: device not valid: {', '.join(invalid)} (hw_valid is False); "
            "check its cable and run stretch_robot_system_check.py"
        )
    if not robot.is_homed():
        raise StretchError("the robot is not homed; run stretch_robot_home.py first")
    return wrist


def wrist_yaw_stops(wrist: Any, sign: float, offset: float) -> tuple[float, float] | None:
    """The wrist's yaw stops (rad) as the Observation reports the yaw (`sign * joint + offset`),
    from stretch_body's calibrated hard limits (`soft_motion_limits["hard"]`, computed from
    the joint's `range_t` and `zero_t`); None when this stretch_body does not report them."""
    try:
        lo, hi = (float(a) for a in wrist.soft_motion_limits["hard"])
    except (AttributeError, KeyError, TypeError, ValueError):
        return None
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return None
    a, b = sign * lo + offset, sign * hi + offset
    return min(a, b), max(a, b)


def check_wrist_stops(
    stops: tuple[float, float] | None, scene: Scene, tolerance: float
) -> tuple[str, str]:
    """Compare the robot's wrist yaw stops with the scene's `robot.wrist_yaw_limits`.

    The simulated people, the scene checks and the recorded scene assume the scene's stops,
    so a robot whose stops differ by more than `tolerance` rad is refused with the values to
    set. Returns the event (kind, cause) that records the comparison: `wrist_stops` with both
    ranges, or `wrist_stops_unknown` when stretch_body does not report them.
    """
    if stops is None:
        note = "stretch_body reports no wrist yaw hard limits; robot.wrist_yaw_limits not checked"
        return "wrist_stops_unknown", note
    lo, hi = stops
    want_lo, want_hi = scene.wrist_yaw_limits
    deg = f"{math.degrees(lo):.1f} to {math.degrees(hi):.1f} deg"
    if max(abs(lo - want_lo), abs(hi - want_hi)) <= tolerance:
        scene_deg = f"{math.degrees(want_lo):.1f} to {math.degrees(want_hi):.1f} deg"
        return "wrist_stops", f"the robot's wrist yaw stops are {deg} (the scene's {scene_deg})"
    raise StretchError(
        f"{scene.source or scene.name}: robot.wrist_yaw_limits: expected this robot's wrist "
        f"yaw stops, [{lo:.6f}, {hi:.6f}] rad ({deg}, from stretch_body's calibrated limits "
        f"through stretch.wrist_yaw_sign and stretch.wrist_yaw_offset), got "
        f"[{want_lo:.6f}, {want_hi:.6f}] rad; set robot.wrist_yaw_limits = [{lo:.6f}, "
        f"{hi:.6f}] in the scene (or stretch.wrist_stops_tolerance to accept the difference)"
    )


def move_arm(
    robot: Any, clock: Clock, lift: float, arm: float, *, tolerance: float, timeout: float
) -> None:
    """Move the lift to `lift` m and the arm to `arm` m once, then wait until both are there.

    Args:
        tolerance: position accepted as reached, m. timeout: time allowed, s.
    """
    robot.lift.move_to(lift)
    robot.arm.move_to(arm)
    robot.push_command()
    deadline = clock.now() + timeout
    while True:
        at_lift = abs(robot.lift.status["pos"] - lift) <= tolerance
        at_arm = abs(robot.arm.status["pos"] - arm) <= tolerance
        if at_lift and at_arm:
            return
        if clock.now() > deadline:
            raise StretchError(
                f"lift/arm did not reach {lift:.3f} m / {arm:.3f} m within "
                f"{timeout:g} s (at {robot.lift.status['pos']:.3f} m / "
                f"{robot.arm.status['pos']:.3f} m); is the runstop pressed?"
            )
        clock.sleep_until(clock.now() + 0.05)


def wait_for_bodies(mocap: PoseSource, config: MocapConfig, clock: Clock) -> None:
    """Wait until motion capture has seen the robot's and the person's bodies; else MocapError."""
    deadline = clock.now() + config.ready_timeout
    names = (config.robot_body, config.human_body)
    while any(mocap.pose(n) is None for n in names):
        if clock.now() > deadline:
            missing = [n for n in names if mocap.pose(n) is None]
            raise MocapError(
                f"motion capture: no frames of {', '.join(missing)} within "
                f"{config.ready_timeout:g} s (seen: {', '.join(mocap.names()) or 'nothing'})"
            )
        clock.sleep_until(clock.now() + 0.02)
