"""`main.py sweep`: a grid of settings, a full simulated study in every cell."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from sandbox.cli.common import add_settings_arguments, jobs, positive_float, recordings_folder
from sandbox.cli.engines import add_engine_arguments, engine_from_args

HELP = "run a simulated study for every cell of a grid of settings (trials.csv, sweep.md)"
EXAMPLE = (
    "example: main.py sweep --robots icmpc,vanilla --participants 24 --seeds 0-4 "
    "--grid icmpc.w_ent=0,0.5,1,2 --grid icmpc.clearance=0.3,0.5,0.7 --out runs/sweep1"
)
DEFAULTS: dict[str, Any] = {
    "scene": "lab",
    "robots": ("icmpc", "vanilla"),
    "participants": 24,
    "seeds": (0,),
    "human": "population",
    "starts": (),
    "max_time": 60.0,
}


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the sweep arguments (those a sweep file may set default to the file's)."""
    p.epilog = EXAMPLE
    p.add_argument("--sweep", metavar="FILE", help="TOML sweep file (study, seeds, grid)")
    p.add_argument("--robots", help="conditions, comma-separated (default: icmpc,vanilla)")
    p.add_argument("--participants", type=int, help="participants per study (default: 24)")
    p.add_argument("--seeds", help="study seeds, e.g. 0-4 or 0,3,7 (default: 0)")
    p.add_argument(
        "--grid",
        action="append",
        default=[],
        metavar="SECTION.KEY=V1,V2,...",
        help="a grid axis (repeatable; the cells are every combination); values that are "
        "lists are separated by ';', e.g. population.speed=0.5,0.9;0.6,1.1",
    )
    p.add_argument("--out", required=True, metavar="DIR", help="sweep folder")
    p.add_argument("--scene", help="scene name or .toml path (default: lab)")
    p.add_argument("--human", help="simulated person (default: population)")
    p.add_argument("--starts", help="start configurations, comma-separated (default: scene's)")
    p.add_argument("--max-time", type=positive_float, help="timeout per trial, s (default: 60)")
    p.add_argument(
        "--jobs", type=jobs, default=0, help="trials at once (default, or 0: one per core)"
    )
    p.add_argument("--resume", action="store_true", help="continue the sweep in DIR")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add_engine_arguments(p)
    add_settings_arguments(p, " for every cell")


def sweep_from_args(args: argparse.Namespace) -> Any:
    """The checked `SweepConfig` of the arguments and the sweep file (options win).

    Raises:
        StudyError, ConfigError, UnknownNameError, UsageError: naming the option or key.
    """
    from agents.config import merge_overrides
    from agents.registry import check_sections, check_values
    from agents.spec import TrialSpec
    from sandbox.cli.common import UsageError, overrides_from
    from sandbox.cli.study import check_names
    from sandbox.simstudy.study import StudyConfig
    from sandbox.simstudy.sweep_config import (
        SweepConfig,
        check_sweep,
        grid_from_options,
        parse_seeds,
    )
    from sandbox.simstudy.sweep_file import read_sweep_file

    given = read_sweep_file(args.sweep) if args.sweep else {"grid": [], "settings": {}}
    check_sections(given["settings"], source=f"{args.sweep}: settings")
    cli = {
        "scene": args.scene,
        "human": args.human,
        "participants": args.participants,
        "max_time": args.max_time,
        "robots": _names(args.robots, "--robots") if args.robots is not None else None,
        "starts": _names(args.starts, "--starts", empty=True) if args.starts else None,
        "seeds": parse_seeds(args.seeds) if args.seeds is not None else None,
    }
    v = {**DEFAULTS, **{k: x for k, x in given.items() if k in DEFAULTS}}
    v.update({k: x for k, x in cli.items() if x is not None})
    if v["participants"] < 1:
        raise UsageError(f"--participants: expected at least 1, got {v['participants']}")
    check_names(v["robots"], v["human"])
    overrides = merge_overrides(given["settings"], overrides_from(args))
    check_values(overrides)
    axes = {a.key: a for a in given["grid"]}
    axes.update({a.key: a for a in grid_from_options(args.grid)})  # --grid wins, key by key
    trial = TrialSpec(
        scene=v["scene"], human=v["human"], max_time=v["max_time"], overrides=overrides
    )
    study = StudyConfig(trial, v["robots"], v["participants"], 0, v["starts"])
    source = args.sweep or "--grid"
    return check_sweep(SweepConfig(study, v["seeds"], tuple(axes.values()), source))


def _names(text: str, option: str, empty: bool = False) -> tuple[str, ...]:
    from sandbox.cli.common import UsageError

    names = tuple(r.strip() for r in text.split(",") if r.strip())
    if (not names and not empty) or len(set(names)) != len(names):
        raise UsageError(f"{option}: expected distinct comma-separated names, got {text!r}")
    return names


def _check_first_trials(cfg: Any) -> None:
    """Build and start each robot's first trial of the first cell: a robot that refuses the
    scene is one line before the sweep starts."""
    from sandbox.cli.study import check_trial
    from sandbox.simstudy.study import StudyConfig
    from sandbox.simstudy.sweep_config import cells_of

    first = cells_of(cfg)[0]
    trial = cfg.study.trial.but(overrides=first.overrides(cfg.study.trial.overrides))
    check_trial(StudyConfig(trial, cfg.study.robots, 1, cfg.seeds[0], cfg.study.starts))


def run(args: argparse.Namespace) -> int:
    """Check, run and report the sweep."""
    from sandbox.simstudy.batch import default_jobs
    from sandbox.simstudy.sweep import run_sweep
    from sandbox.simstudy.sweep_report import write_sweep_report

    cfg = sweep_from_args(args)
    _check_first_trials(cfg)
    engine = engine_from_args(args)
    recordings_folder(args.out, "the sweep")
    n_jobs = args.jobs if args.jobs > 0 else default_jobs(engine)
    try:
        run = run_sweep(
            cfg, args.out, jobs=n_jobs, resume=args.resume, progress=not args.quiet, engine=engine
        )
    except KeyboardInterrupt:
        print(
            f"\ninterrupted; finished trials are in trials.csv: continue with the same command "
            f"and --resume (--out {args.out})",
            file=sys.stderr,
        )
        return 130
    summary = write_sweep_report(run, args.out)
    t = summary["timing"]
    rate = "–" if t["trials_per_s"] is None else f"{t['trials_per_s']:.2f} trials/s"
    print(
        f"{len(run.cells)} cells x {len(cfg.seeds)} seed(s): {run.trials} trials "
        f"({run.runs} distinct); {run.ran} run now in {run.run_wall_s:.1f} s on {n_jobs} "
        f"job(s) ({run.engine}), {rate}; report: {args.out}/sweep.md, rows: "
        f"{args.out}/trials.csv"
    )
    return 0
