"""Many headless trials on all cores: spawn-safe workers, a progress bar, one row per trial.

`run_batch(jobs, n_jobs)` runs `TrialJob`s in a pool of `n_jobs` spawned processes (or in this
process for one job) and returns one row per job in job order. A row holds the trial's summary
(outcome, times, recording) and, unless disabled, its metrics (`sandbox.analysis.metrics`) and the
compact series the study figures use. A trial that raises does not stop the batch: its row has
outcome "error" and the message.

Seeds: `batch_seeds(base, n)` gives trial i the seed base + i, so trial i of a batch is rerun
alone with `rollout --seed BASE+i` and gives the same recording.
"""

from __future__ import annotations

import math
import multiprocessing as mp
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

from agents.spec import TrialSpec
from sandbox.analysis.rows import TrialRow
from sandbox.simstudy.progress import Progress, clock

if TYPE_CHECKING:
    from sandbox.simstudy.engine import RayEngine

__all__ = ["Progress", "TrialJob", "clock", "run_batch", "run_job"]

Row = TrialRow


@dataclass(frozen=True)
class TrialJob:
    """One trial to run: the spec, a key naming it in the batch, and what to compute after.

    Attributes:
        spec: the trial (its `name` is the run directory name under `spec.out`).
        key: identifier of the trial in the batch (a study's trial key, or the index).
        metrics: compute the metrics from the recording after the run.
        series: also return the stick path and binned entropy for the figures.
        analyse_only: do not run; analyse the existing recording at `recording`.
        recording: run directory to analyse when `analyse_only`.
    """

    spec: TrialSpec
    key: str
    metrics: bool = True
    series: bool = False
    analyse_only: bool = False
    recording: str | None = None


def batch_seeds(base: int, n: int) -> list[int]:
    """Seeds of an n-trial batch: base, base + 1, ..., base + n − 1."""
    return [base + i for i in range(n)]


def person_traits(meta: dict[str, Any]) -> dict[str, Any]:
    """Who the person was: the spec and, for a population participant, kind and gait."""
    human = meta.get("human") or {}
    cfg = human.get("config") or {}
    out: dict[str, Any] = {"spec": human.get("spec", human.get("name"))}
    if "kind" in cfg:
        out["kind"] = cfg["kind"]
        if "hesitant" in cfg:  # recordings of the population that had a step-and-pause share
            out["hesitant"] = bool(cfg["hesitant"])
    return out


def analyse(path: str, *, series: bool = False) -> Row:
    """The summary, metrics (and optionally figure series) of the recording at `path`."""
    from agents.recording import load_recording
    from sandbox.analysis.metrics import trial_metrics, trial_series
    from scenes.recorded import scene_from_record

    rec = load_recording(path)
    scene = scene_from_record(rec.meta, f"{path}/meta.json")
    m = trial_metrics(rec, scene)
    ticks = len(rec.t) - (1 if rec.outcome is not None else 0)
    dt = 1.0 / float((rec.meta.get("world") or {}).get("tick_hz", 60.0))
    row: Row = {
        "outcome": m["outcome"],
        "cause": m["cause"],
        "success": m["success"],
        "completion_time_s": m["completion_time_s"],
        "sim_time_s": ticks * dt,
        "ticks": ticks,
        "metrics": m,
        "person": person_traits(rec.meta),
    }
    if series:
        row["series"] = trial_series(rec, scene)
    return row


def run_job(job: TrialJob) -> Row:
    """Run (or only analyse) one trial; never raises for a failure inside the trial."""
    from sandbox.trial import build_trial

    row: Row = {"key": job.key, "seed": job.spec.seed}
    t0 = time.perf_counter()
    try:
        if job.analyse_only:
            row["recording"] = job.recording
        else:
            result = build_trial(job.spec).run()
            o = result.outcome
            row.update(
                {
                    "outcome": o.kind,
                    "cause": o.cause,
                    "success": o.success,
                    "completion_time_s": o.t if o.success else None,
                    "sim_time_s": result.sim_time_s,
                    "ticks": result.ticks,
                    "recording": result.recording,
                }
            )
        recording = row.get("recording")
        if (job.metrics or job.series) and recording:
            analysed = analyse(recording, series=job.series)
            if job.analyse_only:
                row.update(analysed)
            else:  # the run's own summary is exact; keep it
                for key in ("metrics", "series", "person"):
                    if key in analysed:
                        row[key] = analysed[key]  # type: ignore[literal-required]
    except Exception as exc:  # one broken trial must not take the batch down
        cause = f"{type(exc).__name__}: {exc}"
        row.update({"outcome": "error", "cause": cause, "success": False})
    row["wall_time_s"] = time.perf_counter() - t0
    return row


def run_batch(
    jobs: Sequence[TrialJob],
    n_jobs: int = 1,
    *,
    on_row: Callable[[Row], None] | None = None,
    engine: RayEngine | None = None,
) -> list[Row]:
    """Run `jobs` on `n_jobs` processes (or on `engine`); rows come back in job order.

    `on_row` is called in this process as each trial finishes (progress bars, live output).
    With `n_jobs == 1` everything runs here, without a pool. With a `RayEngine` the trials are
    Ray tasks, at most `n_jobs` at once (0: every CPU of the cluster), and their recordings are
    written here (`sandbox.simstudy.engine`). Ctrl-C stops the pool; trials already finished
    keep their recordings (a study can then `--resume`).
    """
    if engine is not None:
        return engine.run(jobs, n_jobs, on_row)
    rows: list[Row | None] = [None] * len(jobs)
    if n_jobs <= 1 or len(jobs) <= 1:
        for i, job in enumerate(jobs):
            rows[i] = run_job(job)
            if on_row:
                on_row(rows[i])  # type: ignore[arg-type]
        return [r for r in rows if r is not None]
    ctx = mp.get_context("spawn")
    pool = ProcessPoolExecutor(max_workers=min(n_jobs, len(jobs)), mp_context=ctx)
    try:
        pending = {pool.submit(run_job, job): i for i, job in enumerate(jobs)}
        while pending:
            finished, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in finished:
                i = pending.pop(fut)
                rows[i] = fut.result()
                if on_row:
                    on_row(rows[i])  # type: ignore[arg-type]
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)
    return [r for r in rows if r is not None]


def rollout_jobs(spec: TrialSpec, n: int, stamp: str) -> list[TrialJob]:
    """`n` copies of `spec` with seeds `batch_seeds(spec.seed, n)`, named `..._tNNN_sSEED`."""
    scene = spec.scene.rsplit("/", 1)[-1].removesuffix(".toml")
    base = spec.name or f"{scene}_{spec.start}_{spec.robot}_{spec.human}_{stamp}"
    width = max(3, len(str(n - 1)))
    return [
        TrialJob(replace(spec, seed=seed, name=f"{base}_t{i:0{width}d}_s{seed}"), str(i))
        for i, seed in enumerate(batch_seeds(spec.seed, n))
    ]


def default_jobs(engine: RayEngine | None = None) -> int:
    """All cores (of the Ray cluster, with a `RayEngine`)."""
    import os

    if engine is not None:
        return engine.cpus()
    return max(
        1,
        len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1),
    )


def iter_values(rows: Iterable[Row], key: str) -> list[float]:
    """Finite values of `metrics[key]` (or the row's own `key`) over rows."""
    out = []
    for r in rows:
        v = (r.get("metrics") or {}).get(key, r.get(key))
        if isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v):
            out.append(float(v))
    return out


SUMMARY_KEYS = (
    ("completion_time_s", "completion time (s)", True),
    ("accel_mps2", "person acceleration (m/s²)", True),
    ("t_low_entropy_s", "time to entropy < 0.1 bit (s)", True),
    ("zigzags", "zig-zags before the obstacle", False),
    ("clearance_stick_m", "min. stick clearance (m)", False),
    ("force_hand_mean_n", "mean hand force (N)", False),
    ("plan_ms_median", "planning median (ms)", False),
    ("plan_ms_p99", "planning p99 (ms)", False),
)


def summary_table(rows: Sequence[Row], wall_s: float, jobs: int) -> str:
    """A plain-text summary of a batch: outcomes, sides and mean (sd) of the main metrics."""
    from collections import Counter

    from sandbox.analysis.stats import describe

    n = len(rows)
    ok = [r for r in rows if r.get("success")]
    outcomes = Counter(str(r.get("outcome")) for r in rows)
    sides = Counter(str((r.get("metrics") or {}).get("side")) for r in rows)
    misses = iter_values(rows, "deadline_misses")
    lines = [
        f"{n} trials on {jobs} job(s) in {wall_s:.1f} s ({n / max(wall_s, 1e-9):.2f} trials/s)",
        f"  success                        {len(ok)}/{n} ({100.0 * len(ok) / max(n, 1):.1f} %)",
        "  outcomes                       "
        + ", ".join(f"{k} {v}" for k, v in outcomes.most_common()),
        "  passing side                   " + ", ".join(f"{k} {v}" for k, v in sides.most_common()),
    ]
    for key, name, only_ok in SUMMARY_KEYS:
        d = describe(iter_values(ok if only_ok else rows, key))
        if d["n"]:
            sd = "" if not math.isfinite(d["sd"]) else f" (sd {d['sd']:.2f})"
            lines.append(f"  {name:30s} {d['mean']:.2f}{sd}, n = {d['n']}")
    if misses:
        lines.append(f"  {'planning deadline misses':30s} {int(sum(misses))}")
    return "\n".join(lines)


def run_rollout_batch(
    spec: TrialSpec, trials: int, jobs: int, as_json: bool, engine: RayEngine | None = None
) -> int:
    """`rollout --trials N --jobs J [--engine ray]`: run, print one JSON line per trial or a
    summary table."""
    import json
    from datetime import datetime

    from sandbox.trial import build_trial

    build_trial(replace(spec, out=None))  # fail early on a bad name, scene or setting
    stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
    jobs_list = rollout_jobs(spec, trials, stamp)
    if engine is not None:
        engine.start()  # before the clock starts: joining a cluster is not trial time
    bar = Progress(len(jobs_list))

    def on_row(row: Row) -> None:
        bar.update(row)
        if as_json:
            print(json.dumps(_flat(row, spec)), flush=True)

    t0 = time.perf_counter()
    try:
        rows = run_batch(jobs_list, jobs, on_row=on_row, engine=engine)
    except KeyboardInterrupt:
        print(f"\ninterrupted after {bar.done} of {len(jobs_list)} trials", file=sys.stderr)
        return 130
    text = summary_table(rows, time.perf_counter() - t0, min(jobs, len(jobs_list)))
    print(text, file=sys.stderr if as_json else sys.stdout)
    return 0


def _flat(row: Row, spec: TrialSpec) -> dict[str, Any]:
    """One trial as one JSON object: the rollout summary keys plus every metric."""
    out: dict[str, Any] = {
        "trial": int(row["key"]),
        "scene": spec.scene,
        "start": spec.start,
        "robot": spec.robot,
        "human": spec.human,
        **{k: v for k, v in row.items() if k not in ("metrics", "series", "key")},
    }
    for k, v in (row.get("metrics") or {}).items():
        out.setdefault(k, v)
    return out
