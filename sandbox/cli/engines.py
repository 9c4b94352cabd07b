"""`--engine local|ray` and `--address`, shared by `study`, `rollout --trials` and `sweep`."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from sandbox.simstudy.engine import RayEngine


def add_engine_arguments(p: argparse.ArgumentParser) -> None:
    """Add `--engine` and `--address` (read by `engine_from_args`)."""
    p.add_argument(
        "--engine",
        choices=("local", "ray"),
        default="local",
        help="where trials run: local worker processes (default) or Ray tasks (the [ray] "
        "extra); with ray, --jobs caps the trials at once (0: every CPU of the cluster)",
    )
    p.add_argument(
        "--address",
        metavar="auto|HOST:PORT",
        help="the Ray cluster to join (default: RAY_ADDRESS if set, else a local Ray on this "
        "machine's cores)",
    )


def engine_from_args(args: argparse.Namespace) -> RayEngine | None:
    """The engine the arguments ask for, joined (None: the local process pool).

    Raises:
        EngineError: Ray missing, a cluster that cannot be reached, `--address` without ray.
    """
    from sandbox.simstudy.engine import make_engine

    engine = make_engine(args.engine, args.address)
    return engine.start() if engine is not None else None
