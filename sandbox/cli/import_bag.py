"""`main.py import BAG`: a ROS 2 bag in the study's layout as run directories."""

from __future__ import annotations

import argparse

HELP = "turn a ROS 2 bag in the study's layout into run directories (replay, analyze)"
EPILOG = """\
examples:
  main.py import bags/RUN                         # a bag written by export or robot --bag
  main.py import rosbag2_2024_03_01-10_00_00 --out recordings/pilot --scene lab
a bag of the study's own (no /cotransport/meta) is cut into trials at the runstop
"""


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the import arguments."""
    p.formatter_class = argparse.RawDescriptionHelpFormatter
    p.epilog = EPILOG
    p.add_argument("bag", metavar="BAG", help="a bag folder (metadata.yaml), or a .mcap/.db3 file")
    p.add_argument("--out", default="recordings", help="recordings folder (default: recordings/)")
    p.add_argument("--scene", default="lab", help="scene of a bag not written here (default: lab)")


def run(args: argparse.Namespace) -> int:
    """Import and print the run directories written."""
    from sandbox.bags.importer import import_bag
    from sandbox.cli.common import UsageError

    try:
        runs = import_bag(args.bag, args.out, args.scene)
    except (FileExistsError, NotADirectoryError):
        what = "expected a folder for the recordings, not a file"
        raise UsageError(f"--out {args.out}: {what}") from None
    for path in runs:
        print(f"wrote {path}")
    return 0
