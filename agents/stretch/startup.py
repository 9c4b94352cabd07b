"""Bringing the Stretch up for a trial: startup, preflight checks, carrying pose, motion capture.

stretch_body reports most start failures by return values, not by raising: `Robot.startup()`
returns False, a device's `hw_valid` is False, `is_homed()` is False. These functions turn each
into a `StretchError` that says what to run or check; `StretchDriver.reset` calls them in order:

    load_stretch_robot()  →  start_robot(robot)  →  preflight(robot, started, output)  →
    check_runstop(robot) (not in a dry run)  →  check_wrist_stops(...)  →
    move_arm(robot, clock, lift, arm)  →  wait_for_bodies(mocap, config, clock)

`load_stretch_robot` (in `agents.stretch.body_import`) is the one place that imports
`stretch_body` (the `[robot]` extra), so the rest of the project imports without it.
The driver captures what stretch_body prints while it starts (`body_import.captured_output`),
and `preflight` reads it, so that a refused startup is one line saying why (no hardware,
another process holds the robot) with stretch_body's lines in the error's `detail`.
`start_robot` puts back the SIGINT handler that stretch_body replaces, so Ctrl-C stays a
KeyboardInterrupt. Waits use the driver's `Clock`.
"""

from __future__ import annotations

import math
import re
import signal
import threading
from pathlib import Path
from typing import TYPE_CHECKING, Any

from agents.stretch.body_import import StretchError
from agents.stretch.clock import Clock
from agents.stretch.mocap import MocapConfig, MocapError, PoseSource
from scenes.robots import StretchModel, model_of_params, model_with_stops

if TYPE_CHECKING:
    from scenes.model import Scene

__all__ = [
    "StretchError",
    "check_runstop",
    "check_wrist_stops",
    "preflight",
    "robot_model",
    "start_robot",
]

# stretch_body 0.7.31 (hello_utils.BODY_FILE): the pid of the process that holds the robot
BODY_PID_FILE = Path("/tmp/stretch_pid_dir/stretch_body_robot_pid.txt")
ANOTHER_PROCESS = "Another process is already using Stretch"  # Robot.startup()'s print
_NO_PORT = re.compile(r"could not open port (/dev/[\w.+-]+)")  # its devices' log lines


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


def startup_refused(output: str) -> StretchError:
    """Why `Robot.startup()` returned False, from what stretch_body printed (`output`)."""
    head = "stretch_body: Robot.startup() returned False"
    if ANOTHER_PROCESS in output:
        try:
            pid = BODY_PID_FILE.read_text(encoding="utf-8").strip()
        except OSError:
            pid = ""
        who = f" (pid {pid}, in {BODY_PID_FILE})" if pid.isdigit() else ""
        return StretchError(
            f"{head}: another process is using the robot{who}; end it, or run "
            "stretch_free_robot_process.py",
            output,
        )
    ports = list(dict.fromkeys(_NO_PORT.findall(output)))
    if ports:
        more = f" and {len(ports) - 1} more of its ports" if len(ports) > 1 else ""
        return StretchError(
            f"{head}: no robot hardware answered (could not open {ports[0]}{more}); run on the "
            "Stretch's own computer with the robot switched on, or rehearse with --driver fake",
            output,
        )
    return StretchError(
        f"{head}; check that the robot is switched on and that no other process holds it "
        "(stretch_free_robot_process.py)",
        output,
    )


def preflight(robot: Any, started: bool, output: str = "") -> Any:
    """The wrist yaw joint of a started robot; StretchError if it cannot be used.

    Args:
        robot: the stretch_body Robot after `start_robot`.
        started: what `start_robot` returned. output: what stretch_body printed meanwhile.
    """
    if not started:
        raise startup_refused(output)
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


def check_runstop(robot: Any) -> None:
    """StretchError when the runstop is engaged: the lift and the arm could not move to the
    carrying pose (a dry run does not move them and does not call this)."""
    if robot.pimu.status["runstop_event"]:
        raise StretchError(
            "the robot's runstop is engaged (pimu runstop_event); release it (press the runstop "
            "button once) and start again, or rehearse the trial with --dry-run"
        )


def robot_model(robot: Any) -> str | None:
    """stretch_body's name of the robot's model (`robot.model_name`: "RE2V0", "SE3"), or None."""
    try:
        name = robot.robot_params["robot"]["model_name"]
    except (AttributeError, KeyError, TypeError):
        return None
    return name if isinstance(name, str) else None


def _model_hint(stops: tuple[float, float], tolerance: float, model_name: str | None) -> str:
    """`this is an SE3 ...: set robot.model = "SE3" ... or ` when a known model's stops are
    this robot's; "" otherwise."""
    model: StretchModel | None = model_of_params(model_name) if model_name else None
    how = f"this is an {model.name} (stretch_body's robot.model_name {model_name})" if model else ""
    if model is None:
        model = model_with_stops(stops, tolerance)
        how = f"this looks like an {model.name} ({model.title})" if model else ""
    if model is None or model_with_stops(stops, tolerance, (model,)) is None:
        return ""
    return f'{how}: set robot.model = "{model.name}" (without robot.wrist_yaw_limits) or '


def check_wrist_stops(
    stops: tuple[float, float] | None,
    scene: Scene,
    tolerance: float,
    model_name: str | None = None,
) -> tuple[str, str]:
    """Compare the robot's wrist yaw stops with the scene's `robot.wrist_yaw_limits`.

    The simulated people, the scene checks and the recorded scene assume the scene's stops,
    so a robot whose stops differ by more than `tolerance` rad is refused with the values to
    set: the robot's own, and the model to name when they are a known model's
    (`scenes.robots.MODELS`; `model_name` is stretch_body's name of the robot's model). Returns
    the event (kind, cause) that records the comparison: `wrist_stops` with both ranges, or
    `wrist_stops_unknown` when stretch_body does not report them.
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
        f"[{want_lo:.6f}, {want_hi:.6f}] rad; {_model_hint(stops, tolerance, model_name)}set "
        f"robot.wrist_yaw_limits = [{lo:.6f}, {hi:.6f}] in the scene (or "
        "stretch.wrist_stops_tolerance to accept the difference)"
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
