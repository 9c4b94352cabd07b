"""Pieces shared by the commands: a parser whose errors are one line, value types that say what
they expected, the trial arguments and the `--set`/`--config` overrides."""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

from agents.config import load_config_file, merge_overrides, parse_set_options

if TYPE_CHECKING:
    from agents.runner import EpisodeResult, EpisodeRunner
    from agents.spec import TrialSpec
    from agents.types import Tick


class UsageError(ValueError):
    """A command-line value that cannot be used; printed as one line, exit code 2."""


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line on stderr (exit code 2), with a pointer
    to `--help` instead of the usage block."""

    def error(self, message: str) -> NoReturn:
        """Print `error: PROG: MESSAGE (see PROG --help)` and exit with code 2."""
        print(f"error: {self.prog}: {message} (see {self.prog} --help)", file=sys.stderr)
        raise SystemExit(2)


def positive_float(text: str) -> float:
    """An argparse type: a finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return value


def whole_number(low: int, expected: str) -> Callable[[str], int]:
    """An argparse type: a whole number >= `low`; `expected` is what the error says is wanted."""

    def parse(text: str) -> int:
        try:
            value = int(text, 10)
        except ValueError:
            value = low - 1
        if value < low:
            raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}")
        return value

    return parse


positive_int = whole_number(1, "a whole number >= 1")
jobs = whole_number(0, "a number of worker processes >= 1 (0: one per core)")
seed = whole_number(0, "a non-negative integer")


def add_trial_arguments(p: argparse.ArgumentParser, *, robot: str, human: str) -> None:
    """`--scene --start --robot --human --seed --max-time --out --set --config`."""
    p.add_argument("--scene", default="lab", help="scene name or path to a .toml (default: lab)")
    p.add_argument("--start", default="side", help="start configuration (default: side)")
    p.add_argument("--robot", default=robot, help=f"robot controller (default: {robot})")
    p.add_argument("--human", default=human, help=f"simulated person (default: {human})")
    p.add_argument("--seed", type=seed, default=0, help="episode seed, >= 0 (default: 0)")
    p.add_argument("--max-time", type=positive_float, default=60.0, help="timeout, s (default: 60)")
    p.add_argument("--out", default="recordings", help="recordings folder (default: recordings/)")
    add_settings_arguments(p)


def add_settings_arguments(p: argparse.ArgumentParser, scope: str = "") -> None:
    """`--set SECTION.KEY=VALUE` (repeatable) and `--config FILE`, read by `overrides_from`."""
    p.add_argument(
        "--set",
        action="append",
        metavar="SECTION.KEY=VALUE",
        help=f"override a setting{scope}, e.g. icmpc.samples=1000 or world.physics_hz=240 "
        "(repeatable)",
    )
    p.add_argument("--config", help="TOML file of [section] settings (--set wins over it)")


def overrides_from(args: argparse.Namespace) -> dict[str, dict[str, Any]]:
    """The merged `--config` file and `--set` options."""
    from agents.registry import check_sections, check_values

    config = getattr(args, "config", None)
    from_file = load_config_file(config) if config else {}
    check_sections(from_file, source=str(config))
    from_cli = parse_set_options(getattr(args, "set", None))
    check_sections(from_cli)
    merged = merge_overrides(from_file, from_cli)
    check_values(merged)
    return merged


def spec_from_args(args: argparse.Namespace, **fields: Any) -> TrialSpec:
    """The `TrialSpec` of the trial arguments (`--scene --start ... --out`, `--set`/`--config`
    and whatever else of the spec's fields `args` holds); `fields` win."""
    import dataclasses

    from agents.spec import TrialSpec

    names = {f.name for f in dataclasses.fields(TrialSpec)} - {"overrides"}
    given = {k: v for k, v in vars(args).items() if k in names}
    return TrialSpec(**{**given, "overrides": overrides_from(args), **fields})


def run_interruptible(
    runner: EpisodeRunner, on_tick: Callable[[Tick], None] | None = None
) -> EpisodeResult | None:
    """`runner.run(on_tick)`; on Ctrl-C (the trial recorded as aborted) say where its
    recording was kept and return None (the command then exits with 130)."""
    try:
        return runner.run(on_tick)
    except KeyboardInterrupt:
        path = getattr(runner.recorder, "path", None)
        print(f"aborted (Ctrl-C); recording kept: {path or 'none'}", file=sys.stderr)
        return None


def recordings_folder(out: str, what: str = "recordings") -> str:
    """Create the `--out` folder (and its parents) or raise UsageError saying why it cannot be.

    Args:
        what: what the folder is for, in the message ("recordings", "the report").
    """
    try:
        Path(out).mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        raise UsageError(f"--out {out}: expected a folder for {what}, not a file") from None
    except OSError as exc:
        raise UsageError(f"--out {out}: cannot create the folder ({exc.strerror})") from None
    return out
