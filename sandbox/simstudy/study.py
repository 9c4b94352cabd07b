"""A simulated within-subject study: the paper's design, run headless from one seed.

Design (method.md §6): every simulated participant meets every robot condition; participant k
meets the conditions in the order of permutation k mod n! (the permutations of the given
condition list in `itertools.permutations` order, so any n! consecutive participants cover
every order once), with one trial per start configuration in the fixed order (side, behind,
front for the lab) within each condition.

Seeds: the trial of participant k from start s has the seed
`SeedSequence([seed, k, index of s]).generate_state(1)[0]`, the same in every condition
(common random numbers: the two robots meet the same person on the same "day", so the
within-subject difference is the robot's alone). With `--human population` participant k is
`population:k`, whose traits are drawn from the study seed and k (`agents.humans.population`).

Folder layout of DIR:
  plan.json          the study's arguments and every trial (written before any trial runs)
  trials/KEY/        one run directory per trial (meta.json + ticks.jsonl)
  trials/_interrupted/  partial recordings of trials cut short, kept, never reused
  summary.json, report.md, trajectories.png, entropy.png

A trial is finished when its meta.json has an outcome other than "aborted"; `--resume` runs
only the unfinished ones and analyses all of them again from their recordings.
"""

from __future__ import annotations

import json
import math
import shutil
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from agents.spec import TrialSpec
from sandbox.analysis import StudyError
from sandbox.analysis.design import condition_order, trial_seed
from sandbox.analysis.rows import TrialRow

if TYPE_CHECKING:
    from sandbox.simstudy.engine import RayEngine

PLAN_VERSION = 1


def _study_trial() -> TrialSpec:
    return TrialSpec(human="population")


@dataclass(frozen=True)
class StudyConfig:
    """The arguments of a simulated study (what `plan.json` records).

    Attributes:
        trial: what every trial shares: the scene, the simulated person ("population" gives
            participant k `population:k`), max_time and the overrides (robot, start and seed
            are each trial's own).
        robots: the conditions, robot specs in this order.
        participants: number of simulated participants. seed: the study's base seed.
        starts: start configurations per condition, in order (empty: the scene's, in order).
    """

    trial: TrialSpec = field(default_factory=_study_trial)
    robots: tuple[str, ...] = ("icmpc", "vanilla")
    participants: int = 24
    seed: int = 0
    starts: tuple[str, ...] = ()


@dataclass(frozen=True)
class PlannedTrial:
    """One trial of the plan: who, which condition, from where, with which seed."""

    key: str
    participant: int
    order: tuple[str, ...]
    position: int  # 0-based index of this trial in the participant's session
    robot: str
    start: str
    seed: int
    human: str


def human_for(cfg: StudyConfig, participant: int) -> str:
    """The person spec of participant k."""
    human = cfg.trial.human
    return f"population:{participant}" if human == "population" else human


def plan_trials(cfg: StudyConfig, starts: tuple[str, ...]) -> list[PlannedTrial]:
    """Every trial of the study, participant by participant, in session order."""
    width = max(2, len(str(cfg.participants - 1)))
    out = []
    for k in range(cfg.participants):
        order = condition_order(cfg.robots, k)
        pos = 0
        for robot in order:
            for j, start in enumerate(starts):
                key = f"p{k:0{width}d}_{pos + 1:02d}_{robot}_{start}".replace(":", "-")
                out.append(
                    PlannedTrial(
                        key,
                        k,
                        order,
                        pos,
                        robot,
                        start,
                        trial_seed(cfg.seed, k, j),
                        human_for(cfg, k),
                    )
                )
                pos += 1
    return out


def spec_for(cfg: StudyConfig, trial: PlannedTrial, trials_dir: Path) -> TrialSpec:
    """The `TrialSpec` of a planned trial (its run directory is trials/KEY)."""
    overrides = {s: dict(t) for s, t in cfg.trial.overrides.items()}
    if cfg.trial.human == "population":
        overrides.setdefault("population", {}).setdefault("seed", cfg.seed)
    return cfg.trial.but(
        start=trial.start,
        robot=trial.robot,
        human=trial.human,
        seed=trial.seed,
        out=str(trials_dir),
        overrides=overrides,
        name=trial.key,
    )


def config_json(cfg: StudyConfig) -> dict[str, Any]:
    """The study's arguments as plan.json records them (one flat table)."""
    t = cfg.trial
    return {
        "scene": t.scene,
        "robots": list(cfg.robots),
        "participants": cfg.participants,
        "seed": cfg.seed,
        "human": t.human,
        "starts": list(cfg.starts),
        "max_time": t.max_time,
        "overrides": t.overrides,
    }


def write_plan(out: Path, cfg: StudyConfig, starts: tuple[str, ...]) -> list[PlannedTrial]:
    """Create DIR and write plan.json; refuse a folder that already holds a study."""
    if (out / "plan.json").exists():
        raise StudyError.saying(
            str(out),
            "plan.json",
            "already holds a study; pass --resume to continue it, or choose a new --out",
        )
    trials = plan_trials(cfg, starts)
    out.mkdir(parents=True, exist_ok=True)
    plan = {
        "version": PLAN_VERSION,
        "config": config_json(cfg),
        "starts": list(starts),
        "trials": [{**asdict(t), "order": list(t.order)} for t in trials],
    }
    tmp = out / "plan.json.tmp"
    tmp.write_text(json.dumps(plan, indent=1) + "\n", encoding="utf-8")
    tmp.replace(out / "plan.json")
    return trials


def read_plan(out: Path, cfg: StudyConfig | None) -> tuple[StudyConfig, list[PlannedTrial]]:
    """Load DIR/plan.json; when `cfg` is given it must match the recorded arguments."""
    path = out / "plan.json"
    try:
        plan = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise StudyError.saying(
            str(out), "plan.json", "no study to resume here; run the study without --resume"
        ) from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise StudyError(str(path), "file", f"JSON ({exc})") from None
    try:
        c = plan["config"]
        trial = TrialSpec(
            scene=c["scene"],
            human=c["human"],
            max_time=float(c["max_time"]),
            overrides=c.get("overrides") or {},
        )
        recorded = StudyConfig(
            trial,
            robots=tuple(c["robots"]),
            participants=int(c["participants"]),
            seed=int(c["seed"]),
            starts=tuple(c["starts"]),
        )
        trials = [PlannedTrial(**{**t, "order": tuple(t["order"])}) for t in plan["trials"]]
    except (KeyError, TypeError, ValueError) as exc:
        raise StudyError(
            str(path),
            "(document)",
            f"the plan a study writes (config and trials); it cannot be read "
            f"({type(exc).__name__}: {exc}); run the study again in a new --out",
        ) from None
    if cfg is not None and config_json(cfg) != config_json(recorded):
        diff = [k for k, v in config_json(cfg).items() if config_json(recorded)[k] != v]
        raise StudyError.saying(
            str(path),
            ", ".join(diff),
            "the study was planned with other values; resume with the same arguments or "
            "choose a new --out",
        )
    return recorded, trials


def is_finished(run_dir: Path) -> bool:
    """True when the run directory's meta.json records an outcome (other than an abort)."""
    try:
        meta = json.loads((run_dir / "meta.json").read_text(encoding="utf-8"))
    except (FileNotFoundError, json.JSONDecodeError):
        return False
    outcome = meta.get("outcome")
    return isinstance(outcome, dict) and outcome.get("kind") not in (None, "aborted")


def set_aside(run_dir: Path, trials_dir: Path) -> Path | None:
    """Move a partial run directory to trials/_interrupted/ (kept, never reused)."""
    if not run_dir.exists():
        return None
    keep = trials_dir / "_interrupted"
    keep.mkdir(exist_ok=True)
    n = 1
    while (target := keep / f"{run_dir.name}_{n}").exists():
        n += 1
    shutil.move(str(run_dir), str(target))
    return target


def mean_or_nan(values: list[float]) -> float:
    """Mean of finite values, NaN when there are none."""
    v = [x for x in values if isinstance(x, int | float) and math.isfinite(x)]
    return float(np.mean(v)) if v else math.nan


@dataclass
class StudyRun:
    """What `run_study` did: the rows of every trial and how long the trials took."""

    config: StudyConfig
    starts: tuple[str, ...]
    trials: list[PlannedTrial]
    rows: list[TrialRow]
    ran: int
    skipped: int
    run_wall_s: float
    total_wall_s: float
    jobs: int


def run_study(
    cfg: StudyConfig,
    out: str | Path,
    *,
    jobs: int = 1,
    resume: bool = False,
    progress: bool = True,
    engine: RayEngine | None = None,
) -> StudyRun:
    """Plan (or resume) the study in `out`, run the unfinished trials, analyse every trial.

    With a `RayEngine` the trials run as Ray tasks and come back with their recordings; the
    finished ones of a resumed study are analysed here.

    Raises:
        StudyError: `out` holds another study, or `--resume` without a plan.
    """
    import time

    from sandbox.simstudy.batch import Progress, TrialJob, run_batch
    from scenes.loader import load_scene

    t0 = time.perf_counter()
    out = Path(out)
    if resume and (out / "plan.json").exists():
        cfg, trials = read_plan(out, cfg)
        starts = cfg.starts or tuple(json.loads((out / "plan.json").read_text())["starts"])
    else:
        scene = load_scene(cfg.trial.scene)
        starts = cfg.starts or scene.start_names
        for s in starts:
            scene.start(s)  # fail early, naming the valid starts
        trials = write_plan(out, cfg, starts)
    trials_dir = out / "trials"
    trials_dir.mkdir(exist_ok=True)
    todo, done = [], []
    for t in trials:
        run_dir = trials_dir / t.key
        if is_finished(run_dir):
            done.append(t)
        else:
            set_aside(run_dir, trials_dir)
            todo.append(t)
    bar = Progress(len(todo), label="trials") if progress and todo else None
    run_jobs = [TrialJob(spec_for(cfg, t, trials_dir), t.key, series=True) for t in todo]
    t_run = time.perf_counter()
    rows = run_batch(run_jobs, jobs, on_row=bar.update if bar else None, engine=engine)
    run_wall = time.perf_counter() - t_run
    again = [
        TrialJob(
            spec_for(cfg, t, trials_dir),
            t.key,
            series=True,
            analyse_only=True,
            recording=str(trials_dir / t.key),
        )
        for t in done
    ]
    rows += run_batch(again, jobs if engine is None else 1)
    by_key = {r["key"]: r for r in rows}
    ordered = []
    for t in trials:
        row = by_key[t.key]
        row.update(
            {
                "participant": t.participant,
                "robot": t.robot,
                "start": t.start,
                "position": t.position,
                "human": t.human,
                "order": list(t.order),
                "seed": t.seed,
            }
        )
        ordered.append(row)
    return StudyRun(
        cfg,
        tuple(starts),
        trials,
        ordered,
        len(todo),
        len(done),
        run_wall,
        time.perf_counter() - t0,
        jobs,
    )
