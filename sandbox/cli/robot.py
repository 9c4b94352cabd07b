"""`main.py robot`: run the agent on the Stretch (or the fake lab) with the operator console."""

from __future__ import annotations

import argparse
import sys

from sandbox.cli.common import add_settings_arguments, positive_float, seed, spec_from_args

HELP = "run a trial on the Stretch (or --driver fake) with a terminal operator console"

EPILOG = """\
faults (--inject KIND@SECONDS[+DURATION], repeatable):
  stale_mocap, frozen_odom, runstop, yaw_flip (lasting; need --driver fake),
  exception, nan, slow_plan (the agent's next plan)
examples:
  main.py robot --scene lab --start side --robot icmpc --mocap natnet://192.168.1.10
  main.py robot --driver fake --inject stale_mocap@5 --inject runstop@12+3 --max-time 40
"""


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the robot arguments."""
    p.formatter_class = argparse.RawDescriptionHelpFormatter
    p.epilog = EPILOG
    p.add_argument("--scene", default="lab", help="scene name or path to a .toml (default: lab)")
    p.add_argument("--start", default="side", help="start configuration (default: side)")
    p.add_argument("--robot", default="icmpc", help="robot controller (default: icmpc)")
    p.add_argument("--mocap", help="motion capture, natnet://SERVER[:PORT][?local=IP&mode=unicast]")
    p.add_argument("--dry-run", action="store_true", help="compute and record, never move")
    p.add_argument(
        "--driver",
        choices=("stretch", "fake"),
        default="stretch",
        help="the real robot, or a fake robot and lab (default: stretch)",
    )
    p.add_argument(
        "--inject", action="append", metavar="KIND@SECONDS[+DURATION]", help="inject a fault"
    )
    p.add_argument("--max-time", type=positive_float, default=60.0, help="end the trial after S s")
    p.add_argument("--seed", type=seed, default=0, help="episode seed, >= 0 (default: 0)")
    p.add_argument("--out", default="recordings", help="recordings folder (default: recordings/)")
    p.add_argument(
        "--person",
        default="committed:left",
        help="the fake lab's simulated person (default: committed:left)",
    )
    p.add_argument(
        "--speed",
        type=positive_float,
        help="fake driver: run at this multiple of real time (default: as fast as possible)",
    )
    p.add_argument(
        "--bag",
        nargs="?",
        const="mcap",
        choices=("mcap", "sqlite3"),
        help="also write RUN/bag, a ROS 2 bag (default storage: mcap)",
    )
    p.add_argument(
        "--verbose",
        action="store_true",
        help="when the robot cannot start, also print what stretch_body printed",
    )
    add_settings_arguments(p)


def _robot_error(exc: Exception, recorder: object, verbose: bool) -> int:
    """Print the one line of a robot or motion-capture error (stretch_body's own output below
    it with --verbose) and the recording, if the trial had started; exit code 2."""
    detail = getattr(exc, "detail", "")
    hint = " (--verbose shows stretch_body's output)" if detail and not verbose else ""
    print(f"error: {exc}{hint}", file=sys.stderr)
    if detail and verbose:
        print(detail.rstrip("\n"), file=sys.stderr)
    rec = getattr(recorder, "path", None)
    if rec:
        print(f"recording: {rec}", file=sys.stderr)
    return 2


def run(args: argparse.Namespace) -> int:
    """Build the session, run it under the console, print the outcome and the recording."""
    from agents.stretch.console import Console
    from agents.stretch.driver import StretchError
    from agents.stretch.mocap import MocapError
    from agents.stretch.session import build_robot_session

    spec = spec_from_args(args, human=args.person, inject=tuple(args.inject or ()))
    try:
        session = build_robot_session(spec)
    except StretchError as exc:
        return _robot_error(exc, None, args.verbose)
    bag = None
    if args.bag and session.recorder is not None:  # rosbags stays out of the robot's payload
        from sandbox.bags.live import BagRecorder

        bag = session.runner.recorder = BagRecorder(session.recorder, args.bag)
    dry = " (dry run)" if spec.dry_run else ""
    title = (
        f"robot {spec.robot} on {spec.driver}{dry} · scene {spec.scene}/{spec.start} · "
        f"mocap {spec.mocap or 'fake lab'}"
    )
    console = Console(session.runner, session.safety, title)
    try:
        with console:
            result = session.runner.run(on_tick=console.on_tick)
    except (StretchError, MocapError) as exc:
        return _robot_error(exc, session.recorder, args.verbose)
    except KeyboardInterrupt:
        rec = getattr(session.recorder, "path", None)
        print(f"aborted (Ctrl-C); the robot was stopped\nrecording: {rec}")
        return 130
    o = result.outcome
    print(
        f"{o.kind} ({o.cause}) at {o.t:.2f} s; {result.ticks} ticks, {result.wall_time_s:.2f} s "
        f"wall\nrecording: {result.recording}"
    )
    if bag is not None:
        print(f"bag: {bag.bag_path}")
    return 0
