"""Argument parsing and dispatch. Each command is a module with `HELP`, `add_arguments(p)` and
`run(args) -> int`; modules import heavy libraries inside `run` so `--help` stays fast.

Bad input (a scene, a config value, a name) prints one line naming the file, the key and what
was expected (a file with several mistakes: one such line for each), and exits with code 2; no
traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from agents.config import ConfigError
from agents.recording import RecordingError
from agents.registry import UnknownNameError
from agents.stretch.mocap import MocapError
from sandbox.cli.common import OneLineParser, UsageError
from sandbox.simstudy.engine import EngineError
from scenes.toml_table import TableError

__all__ = ["COMMANDS", "USER_ERRORS", "UsageError", "build_parser", "main"]

COMMANDS: dict[str, str] = {
    "rollout": "sandbox.cli.rollout",
    "scenes": "sandbox.cli.scenes",
    "play": "sandbox.cli.play",
    "demo": "sandbox.cli.demo",
    "replay": "sandbox.cli.replay",
    "study": "sandbox.cli.study",
    "check": "sandbox.cli.check",
    "pilot": "sandbox.cli.pilot",
    "analyze": "sandbox.cli.analyze",
    "robot": "sandbox.cli.robot",
    "export": "sandbox.cli.export",
    "import": "sandbox.cli.import_bag",
    "sweep": "sandbox.cli.sweep",
}
# bad input (a scene, study or session file, a setting, a name, a recording) and motion
# capture or a Ray cluster that cannot be reached (a tracked person, --engine ray): one line,
# exit 2
USER_ERRORS = (TableError, ConfigError, UnknownNameError, RecordingError, MocapError, EngineError)


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with one subparser per command."""
    parser = OneLineParser(
        prog="main.py",
        description="A 2D physics sandbox for human-robot collaborative transport: a person and "
        "a Hello Robot Stretch carry a stick past obstacles; the robot runs IC-MPC. With no "
        "command: the interactive sandbox when there is a display, otherwise a headless demo.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, module_name in COMMANDS.items():
        module = importlib.import_module(module_name)
        p = sub.add_parser(name, help=module.HELP, description=module.HELP)
        module.add_arguments(p)
        p.set_defaults(_run=module.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Parse `argv` and run the command; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        if getattr(args, "_run", None) is None:
            from sandbox.cli import default

            return default.run(args)
        return int(args._run(args))
    except USER_ERRORS + (UsageError,) as exc:
        for line in str(exc).splitlines() or [""]:  # a file's every mistake, one per line
            print(f"error: {line}", file=sys.stderr)
        return 2
