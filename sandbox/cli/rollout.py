"""`main.py rollout`: one headless trial, recorded, with a printed summary."""

from __future__ import annotations

import argparse
import json
import math
import tempfile
from typing import TYPE_CHECKING, Any

from sandbox.cli.common import (
    add_trial_arguments,
    jobs,
    recordings_folder,
    run_interruptible,
    spec_from_args,
)
from sandbox.cli.engines import add_engine_arguments, engine_from_args

if TYPE_CHECKING:
    from agents.runner import EpisodeResult
    from agents.spec import TrialSpec
    from sandbox.progress import TrialProgress

HELP = "run one headless trial, write its recording and print a summary"
EXAMPLE = (
    "example: main.py rollout --scene lab --start side --robot icmpc --human committed:left "
    "--seed 0 --json"
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the rollout arguments."""
    p.epilog = EXAMPLE
    add_trial_arguments(p, robot="icmpc", human="population")
    p.add_argument(
        "--no-record",
        action="store_true",
        help="keep no recording (with --trials they go to a temporary folder, removed at the end)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object instead of text")
    p.add_argument("--debug", action="store_true", help="record rollouts and every info array")
    p.add_argument(
        "--trials", type=int, default=1, help="run N trials, seeds SEED..SEED+N-1 (default: 1)"
    )
    p.add_argument(
        "--jobs", type=jobs, default=0, help="worker processes (default, or 0: one per core)"
    )
    add_engine_arguments(p)


def summary(
    result: EpisodeResult, spec: TrialSpec, progress: TrialProgress | None = None
) -> dict[str, Any]:
    """The JSON summary of one trial: what ran, how it ended, how long it took, where it went.

    `completion_time_s` is the time of the outcome for a success and None otherwise;
    `sim_time_s` is simulated time, `wall_time_s` the time the run took on this machine;
    `closest_to_goal_m` the closest the stick came to the goal and, for a timeout, `holdup`
    what held the team up at the end (from `progress`, when given).
    """
    o = result.outcome
    extra: dict[str, Any] = {}
    if progress is not None and math.isfinite(progress.closest_m):
        extra["closest_to_goal_m"] = round(progress.closest_m, 3)
        if o.kind == "timeout":
            extra["holdup"] = progress.explain()
    return {
        "scene": spec.scene,
        "start": spec.start,
        "robot": spec.robot,
        "human": spec.human,
        "seed": spec.seed,
        "outcome": o.kind,
        "cause": o.cause,
        "success": o.success,
        "completion_time_s": o.t if o.success else None,
        "sim_time_s": result.sim_time_s,
        "wall_time_s": result.wall_time_s,
        "ticks": result.ticks,
        "recording": result.recording,
        "faults": {k: {"events": n, "first": first} for k, (n, first) in result.faults.items()},
        **extra,
    }


def describe(s: dict[str, Any], t: float) -> str:
    """The summary as two or three readable lines."""
    speed = s["sim_time_s"] / max(s["wall_time_s"], 1e-9)
    faults = "".join(
        f"  {kind}: {f['events']} event(s), the first: {f['first'][:120]}\n"
        for kind, f in s.get("faults", {}).items()
    )
    holdup = f"  {s['holdup']}\n" if s.get("holdup") else ""
    return (
        f"{s['outcome']} at {t:.2f} s: {s['cause']}\n{holdup}"
        f"  {s['scene']}/{s['start']}, robot {s['robot']}, person {s['human']}, seed {s['seed']}: "
        f"{s['ticks']} ticks in {s['wall_time_s']:.2f} s ({speed:.0f}x real time)\n"
        f"{faults}  recording: {s['recording'] or 'none'}"
    )


def run(args: argparse.Namespace) -> int:
    """Run the trial and print its summary; Ctrl-C ends it as `aborted`, recording kept."""
    from sandbox.progress import TrialProgress
    from sandbox.trial import build_trial, check_trial_starts

    out = None if args.no_record else recordings_folder(args.out)
    spec = spec_from_args(args, out=out)
    if args.trials != 1:
        from sandbox.cli.common import UsageError

        if args.trials < 1:
            raise UsageError(f"--trials: expected at least 1, got {args.trials}")
        check_trial_starts(spec)
        if spec.out is not None:
            return _batch(spec, args)
        with tempfile.TemporaryDirectory(prefix="rollout_") as tmp:  # the summary reads them
            return _batch(spec.but(out=tmp), args)
    runner = build_trial(spec)
    progress = TrialProgress()
    result = run_interruptible(runner, on_tick=lambda tick: progress.add(tick, runner.scene))
    if result is None:
        return 130
    s = summary(result, spec, progress)
    print(json.dumps(s) if args.json else describe(s, result.outcome.t))
    return 0


def _batch(spec: TrialSpec, args: argparse.Namespace) -> int:
    from sandbox.simstudy.batch import default_jobs, run_rollout_batch

    engine = engine_from_args(args)
    n_jobs = args.jobs or default_jobs(engine)
    return run_rollout_batch(spec, args.trials, n_jobs, args.json, engine)
