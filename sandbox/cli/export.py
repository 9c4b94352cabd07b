"""`main.py export RUN --to bag`: a run directory (or every run of a folder) as a ROS 2 bag."""

from __future__ import annotations

import argparse

HELP = "write a run directory (or with --all every run under a folder) as a ROS 2 bag"
EPILOG = """\
examples:
  main.py export recordings/RUN --to bag                   # bags/RUN (MCAP)
  main.py export recordings/RUN --to bag --storage sqlite3 --out /tmp/bags
  main.py export recordings/paper --to bag --all           # every trial of a study or pilot
the topics and frames: see the README (ROS 2 bags)
"""


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the export arguments."""
    p.formatter_class = argparse.RawDescriptionHelpFormatter
    p.epilog = EPILOG
    p.add_argument("run", metavar="RUN", help="a run directory, or a folder of them with --all")
    p.add_argument("--to", choices=("bag",), required=True, help="the format (bag: ROS 2 bag)")
    p.add_argument(
        "--storage",
        choices=("mcap", "sqlite3"),
        default="mcap",
        help="the bag's storage (default: mcap)",
    )
    p.add_argument("--out", default="bags", help="folder for the bags (default: bags/)")
    p.add_argument("--all", action="store_true", help="export every run under the folder RUN")


def run(args: argparse.Namespace) -> int:
    """Export and print where each bag went."""
    from sandbox.bags.export import export_runs
    from sandbox.cli.common import UsageError

    try:
        bags = export_runs(args.run, args.out, args.storage, every=args.all)
    except (FileExistsError, NotADirectoryError):
        raise UsageError(f"--out {args.out}: expected a folder for the bags, not a file") from None
    for bag in bags:
        print(f"wrote {bag}")
    return 0
