"""`main.py demo`: a guided tour of what the robot believes and why IC-MPC differs from
Vanilla-MPC, with a simulated person; Enter turns the page; the last page hands over the keys."""

from __future__ import annotations

import argparse

from sandbox.cli.play import add_window_arguments, parse_size, prepare_video

HELP = "a guided tour of the prior, the likelihood, the entropy and IC-MPC vs Vanilla-MPC"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the demo arguments."""
    p.add_argument(
        "--record",
        default="recordings",
        metavar="DIR",
        help="folder for the tour's recordings (default: recordings/)",
    )
    p.add_argument("--no-record", action="store_true", help="do not record the tour's trials")
    p.add_argument("--page", type=int, default=1, help="open the tour at this page (default: 1)")
    add_window_arguments(p)


def run(args: argparse.Namespace) -> int:
    """Run the tour."""
    from sandbox.cli.common import UsageError

    prepare_video(args)
    from sandbox.app import App, AppOptions
    from sandbox.ui.tour import PAGES, Tour

    if not 1 <= args.page <= len(PAGES):
        raise UsageError(f"--page: expected 1..{len(PAGES)}, got {args.page}")
    tour = Tour()
    tour.index = args.page - 1
    from agents.spec import TrialSpec

    opts = AppOptions(
        TrialSpec(human="keyboard", out=None if args.no_record else args.record),
        size=parse_size(args.size),
        fps=args.fps,
        frames=args.frames,
        screenshot=args.screenshot,
        stats=args.stats,
    )
    return App(opts, tour=tour).run()
