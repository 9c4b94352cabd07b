"""`main.py analyze recordings/STUDY`: the pilot's metrics, scales, tests, report and figures."""

from __future__ import annotations

import argparse

HELP = "analyse a pilot study folder (session files and recordings): report.md, summary.json, plots"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the analyze arguments."""
    p.add_argument("folder", metavar="DIR", help="the study's recordings, e.g. recordings/paper")
    p.add_argument("--out", metavar="DIR", help="where to write the report (default: DIR)")


def run(args: argparse.Namespace) -> int:
    """Analyse and print where the report went, with the headline numbers."""
    from pathlib import Path

    from sandbox.cli.common import UsageError
    from sandbox.pilot.analyze import analyze

    try:  # the study folder is read and checked before anything is written
        summary = analyze(args.folder, args.out)
    except (FileExistsError, NotADirectoryError):
        what = "expected a folder for the report, not a file"
        raise UsageError(f"--out {args.out}: {what}") from None
    out = Path(args.out or args.folder)
    q = summary["quality"]
    counts = {k: len(q[k]) for k in ("aborted", "repeated", "interrupted", "missing_recordings")}
    print(
        f"{len(summary['study']['participants'])} participant(s), {len(summary['trials'])} "
        f"trials analysed; {counts['aborted']} aborted, {counts['repeated']} repeated, "
        f"{counts['interrupted']} interrupted, {counts['missing_recordings']} recordings missing, "
        f"{len(summary['subjective']['incomplete'])} questionnaires incomplete"
    )
    for name, c in summary["conditions"].items():
        print(f"  {name:14s} success {c['successes']}/{c['trials']}")
    print(f"report: {out / 'report.md'}\nsummary: {out / 'summary.json'}")
    return 0
