"""`main.py play`: the interactive sandbox (keyboard or gamepad person, a robot controller)."""

from __future__ import annotations

import argparse
import os

from agents.registry import AGENTS, known_specs
from sandbox.cli.common import add_settings_arguments, positive_float, positive_int, seed

HELP = "open the interactive sandbox: walk the person with the keyboard or a gamepad"


def add_window_arguments(p: argparse.ArgumentParser) -> None:
    """`--frames --screenshot --stats --size --fps` (shared with `demo`)."""
    p.add_argument(
        "--frames", type=positive_int, help="run this many frames, then exit (scripts, tests)"
    )
    p.add_argument("--screenshot", metavar="PNG", help="save the last frame as a PNG")
    p.add_argument("--stats", action="store_true", help="print frame-time figures at the end")
    p.add_argument("--size", default="1280x800", help="window size WxH in pixels (1280x800)")
    p.add_argument("--fps", type=positive_int, default=60, help="frame rate (default: 60)")


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the play arguments."""
    p.add_argument("--scene", default="lab", help="scene name or path to a .toml (default: lab)")
    p.add_argument("--start", default="side", help="start configuration (default: side)")
    p.add_argument(
        "--robot",
        default=None,
        help=f"robot controller: {', '.join(known_specs(AGENTS))} (default: icmpc)",
    )
    p.add_argument(
        "--human",
        default="keyboard",
        help="who walks the person: keyboard (keyboard or gamepad, the default) or a "
        "simulated person such as committed:left",
    )
    p.add_argument("--seed", type=seed, default=0, help="episode seed, >= 0 (default: 0)")
    p.add_argument("--max-time", type=positive_float, default=60.0, help="timeout, s (default: 60)")
    p.add_argument(
        "--record",
        default="recordings",
        metavar="DIR",
        help="folder for every trial's recording (default: recordings/)",
    )
    p.add_argument("--no-record", action="store_true", help="do not record the trials")
    p.add_argument("--debug", action="store_true", help="record rollouts and every info array")
    add_settings_arguments(p)
    add_window_arguments(p)


def parse_size(text: str) -> tuple[int, int]:
    """'1280x800' → (1280, 800); UsageError otherwise."""
    from sandbox.cli.common import UsageError

    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise UsageError(f"--size: expected WIDTHxHEIGHT in pixels, got {text!r}") from None
    if w < 640 or h < 480:
        raise UsageError(f"--size: expected at least 640x480, got {text!r}")
    return w, h


def prepare_video(args: argparse.Namespace) -> None:
    """Quiet pygame; with --frames and no display, draw into memory (SDL's dummy driver)."""
    from sandbox.cli.common import UsageError
    from sandbox.cli.default import has_display

    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    if not has_display():
        if args.frames is None:
            raise UsageError("no display: run with --frames N (and --screenshot) or set DISPLAY")
        os.environ["SDL_VIDEODRIVER"] = "dummy"
    os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
    if args.frames is not None and args.frames < 1:
        raise UsageError(f"--frames: expected a positive number of frames, got {args.frames}")


def run(args: argparse.Namespace) -> int:
    """Open the window and run until Esc (or --frames)."""
    from agents.registry import AGENTS
    from sandbox.cli.common import UsageError, overrides_from
    from scenes.loader import load_scene

    prepare_video(args)
    scene = load_scene(args.scene)
    if args.start not in scene.start_names:
        raise UsageError(
            f"--start: scene {scene.name!r} has no start {args.start!r}; "
            f"expected one of {', '.join(scene.start_names)}"
        )
    robot = args.robot or ("icmpc" if "icmpc" in AGENTS else "straight")
    if args.robot is None and robot == "icmpc" and len(scene.obstacles) > 1:
        robot = "icmpc:paper"  # the released model knows one obstacle; the paper's knows m
    from agents.spec import TrialSpec
    from sandbox.app import App, AppOptions

    trial = TrialSpec(
        scene=args.scene,
        start=args.start,
        robot=robot,
        human=args.human,
        seed=args.seed,
        max_time=args.max_time,
        out=None if args.no_record else args.record,
        overrides=overrides_from(args),
        debug=args.debug,
    )
    opts = AppOptions(
        trial,
        size=parse_size(args.size),
        fps=args.fps,
        frames=args.frames,
        screenshot=args.screenshot,
        stats=args.stats,
    )
    try:
        app = App(opts)
    except (ValueError, KeyError) as exc:
        raise UsageError(f"cannot start the trial: {exc}") from None
    return app.run()
