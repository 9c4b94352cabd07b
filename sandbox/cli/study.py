"""`main.py study`: the paper's within-subject comparison, run in simulation."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from sandbox.cli.common import add_settings_arguments, jobs, positive_float, recordings_folder, seed
from sandbox.cli.engines import add_engine_arguments, engine_from_args

if TYPE_CHECKING:
    from sandbox.simstudy.study import StudyConfig

HELP = "run a simulated within-subject study (counterbalanced conditions) and write its report"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the study arguments."""
    p.add_argument("--scene", default="lab", help="scene name or .toml path (default: lab)")
    p.add_argument(
        "--robots",
        default="icmpc,vanilla",
        help="conditions, comma-separated (default: icmpc,vanilla)",
    )
    p.add_argument(
        "--participants", type=int, default=24, help="simulated participants (default: 24)"
    )
    p.add_argument("--seed", type=seed, default=0, help="the study's seed, >= 0 (default: 0)")
    p.add_argument("--out", required=True, metavar="DIR", help="study folder (recordings, report)")
    p.add_argument(
        "--human",
        default="population",
        help="simulated person; 'population' draws participant k's traits (default: population)",
    )
    p.add_argument(
        "--starts",
        help="start configurations per condition, comma-separated "
        "(default: the scene's, in order: side,behind,front for the lab)",
    )
    p.add_argument(
        "--max-time", type=positive_float, default=60.0, help="timeout per trial, s (default: 60)"
    )
    p.add_argument(
        "--jobs", type=jobs, default=0, help="worker processes (default, or 0: one per core)"
    )
    p.add_argument(
        "--resume", action="store_true", help="continue a study in DIR; finished trials are kept"
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add_engine_arguments(p)
    add_settings_arguments(p, " for every trial")


def run(args: argparse.Namespace) -> int:
    """Plan, run and report the study."""
    from agents.spec import TrialSpec
    from sandbox.analysis import StudyError
    from sandbox.cli.common import UsageError, overrides_from
    from sandbox.simstudy.batch import default_jobs
    from sandbox.simstudy.study import StudyConfig, run_study
    from sandbox.simstudy.writeup import write_study

    robots = tuple(r.strip() for r in args.robots.split(",") if r.strip())
    if not robots or len(set(robots)) != len(robots):
        raise UsageError(
            f"--robots: expected distinct comma-separated robot names, got {args.robots!r}"
        )
    if args.participants < 1:
        raise UsageError(f"--participants: expected at least 1, got {args.participants}")
    if not args.max_time > 0:
        raise UsageError(f"--max-time: expected a positive duration in s, got {args.max_time}")
    check_names(robots, args.human)
    starts = tuple(s.strip() for s in (args.starts or "").split(",") if s.strip())
    trial = TrialSpec(
        scene=args.scene, human=args.human, max_time=args.max_time, overrides=overrides_from(args)
    )
    cfg = StudyConfig(trial, robots, args.participants, args.seed, starts)
    check_trial(cfg)
    engine = engine_from_args(args)
    recordings_folder(args.out)
    n_jobs = args.jobs if args.jobs > 0 else default_jobs(engine)
    try:
        run = run_study(
            cfg,
            args.out,
            jobs=n_jobs,
            resume=args.resume,
            progress=not args.quiet,
            engine=engine,
        )
    except StudyError as exc:
        raise UsageError(str(exc)) from None
    except KeyboardInterrupt:
        print(
            f"\ninterrupted; finished trials are kept: continue with the same command and "
            f"--resume (--out {args.out})",
            file=sys.stderr,
        )
        return 130
    trial = run.config.trial
    summary = write_study(run, args.out, notes=_notes(trial.human, trial.overrides))
    _print(summary, args.out)
    return 0


def check_names(robots: tuple[str, ...], human: str) -> None:
    from agents.registry import check_name

    for r in robots:
        check_name(r, "robot")
    check_name(human, "human")


def check_trial(cfg: StudyConfig) -> None:
    """Build and start the first planned trial of each robot before the study starts, so that
    a bad setting (`--set committed.nope=1`, a trait the population draws) or a robot that
    refuses the scene (the reference profile with two obstacles) is one line and exit code 2,
    not an error recorded in every trial."""
    from sandbox.simstudy.study import PlannedTrial, plan_trials, spec_for
    from sandbox.trial import check_trial_starts
    from scenes.loader import load_scene

    first: dict[str, PlannedTrial] = {}
    for trial in plan_trials(cfg, cfg.starts or load_scene(cfg.trial.scene).start_names):
        first.setdefault(trial.robot, trial)
    for trial in first.values():
        check_trial_starts(spec_for(cfg, trial, Path(".")))


def _notes(human: str, overrides: Mapping[str, Mapping[str, Any]]) -> list[str]:
    if human != "population":
        return [f"Every participant is `{human}` (the trial seeds differ)."]
    from agents.config import apply_overrides
    from agents.humans.population import PopulationConfig, describe

    cfg = apply_overrides(PopulationConfig(), overrides.get("population"), "population")
    return ["## The simulated population", "", describe(cfg)]


def _print(summary: dict, out: str) -> None:
    from sandbox.analysis.report import pair_text, table_md

    t = summary["timing"]
    rate = "–" if t["trials_per_s"] is None else f"{t['trials_per_s']:.2f} trials/s"
    print("\n".join(table_md(summary)[:-2]))
    for key in ("success", "completion_time_s", "accel_mps2"):
        for pr in summary["tests"][key]["pairwise"]:
            print(f"  {key}: {pr['a']} − {pr['b']}: {pair_text(pr)}")
    print(
        f"{t['trials_run']} trials run ({t['trials_skipped']} already finished) in "
        f"{t['run_wall_s']:.1f} s on {t['jobs']} job(s), {rate}; report: {out}/report.md",
        file=sys.stdout,
    )
