"""Calibrate the simulated population on the paper's IC-MPC and Vanilla-MPC figures, check it on
held-out seeds, predict VRNN, and write the report.

    python bench/calibrate.py --out runs/calibration          # the whole calibration, 2 jobs
    python bench/calibrate.py --out runs/calibration --resume # continue after a kill
    python bench/calibrate.py --out runs/cal --report-only    # rewrite the report from it
    python bench/calibrate.py --out runs/calibration --passes 1  # the cheap pass only

The targets, the loss and the search space are `sandbox.simstudy.calibration`'s. The search is a
coordinate descent over its `PARAMETERS` run on the sweep machinery (`main.py sweep`'s
`run_sweep`: one sweep per step, its grid the values of one parameter, the others at the best so
far; every cell of a step meets the same participants with the same trial seeds, so the cells
compare on common random numbers). Two passes, cheap first:

  1. each parameter over its listed values, 12 participants of study seed 100 (72 trials a cell);
  2. each parameter at the best and one step either side, 24 participants of study seed 101
     (144 trials a cell).

The best population of pass 2 is then run on study seeds 10-14, which the fit never saw (24
participants each, IC-MPC, Vanilla-MPC and, when its checkpoint is found, VRNN as the
out-of-sample prediction), and `report.md` and `calibration.png` are written from those trials.

The trials run the robots as the study ran them: the released nodes, with no geofence, so this
project's safety layer is off (`safety.enabled = false`; a stick that leaves the workspace is an
out_of_bounds failure, as in the study). The held-out seeds are run once more with the safety
layer on, for IC-MPC and Vanilla-MPC, and reported beside (`--no-safety-check` skips it).
Every step is a sweep folder under DIR/fit/ (DIR/check/ for the held-out seeds), so `--resume`
loses at most the trials in flight. `calibration.json` holds every evaluation (settings, loss,
figures) and the budget (trials and wall time per pass).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from agents.spec import TrialSpec  # noqa: E402
from sandbox.simstudy.calibration import (  # noqa: E402
    PARAMETERS,
    Parameter,
    condition_figures,
    loss,
    loss_terms,
    rows_from_csv,
)
from sandbox.simstudy.study import StudyConfig  # noqa: E402
from sandbox.simstudy.sweep import run_sweep  # noqa: E402
from sandbox.simstudy.sweep_config import GridAxis, SweepConfig, check_sweep  # noqa: E402

PASSES: tuple[tuple[int, tuple[int, ...]], ...] = ((12, (100,)), (24, (101,)))  # (n, seeds)
CHECK_SEEDS: tuple[int, ...] = (10, 11, 12, 13, 14)
CHECK_PARTICIPANTS = 24


@dataclass
class Search:
    """The calibration's state: the best value of each parameter, every evaluation so far."""

    out: Path
    jobs: int
    resume: bool
    engine: Any = None
    best: dict[str, float] = field(default_factory=dict)
    safety: bool = False  # run the trials with this project's safety layer
    evaluations: list[dict[str, Any]] = field(default_factory=list)
    budget: list[dict[str, Any]] = field(default_factory=list)

    def settings(self, values: dict[str, float]) -> dict[str, dict[str, Any]]:
        """The `population.*` overrides of a candidate."""
        out: dict[str, dict[str, Any]] = {}
        for p in PARAMETERS:
            section, _, key = p.key.partition(".")
            out.setdefault(section, {})[key] = p.setting(values[p.name])
        return out

    def known(self, values: dict[str, float], participants: int, seeds: tuple[int, ...]):  # type: ignore[no-untyped-def]
        """The evaluation of `values` at this budget, if there is one."""
        for e in self.evaluations:
            if (
                e["values"] == values
                and e["participants"] == participants
                and tuple(e["seeds"]) == tuple(seeds)
            ):
                return e
        return None


def _sweep(
    s: Search,
    folder: Path,
    base: dict[str, dict[str, Any]],
    axis: GridAxis,
    participants: int,
    seeds: tuple[int, ...],
    robots: tuple[str, ...] = ("icmpc", "vanilla"),
) -> tuple[list[dict[str, Any]], float, int]:
    """One sweep: the rows of its trials, its wall time (s) and the trials it ran now."""
    overrides = {**base, "safety": {"enabled": s.safety}}
    trial = TrialSpec(human="population", overrides=overrides)
    study = StudyConfig(trial=trial, robots=robots, participants=participants)
    cfg = check_sweep(SweepConfig(study=study, seeds=seeds, grid=(axis,), source="calibrate"))
    resume = (folder / "sweep.json").exists()
    if resume and not s.resume:
        raise SystemExit(f"{folder}: holds a sweep; pass --resume to continue it")
    t0 = time.perf_counter()
    run = run_sweep(cfg, folder, jobs=s.jobs, resume=resume, progress=False, engine=s.engine)
    return rows_from_csv(run.rows), time.perf_counter() - t0, run.ran


def coordinate_step(s: Search, stage: int, p: Parameter, candidates: list[float]) -> None:
    """Sweep `p` over `candidates` with the others at their best; keep the best."""
    participants, seeds = PASSES[stage]
    fresh = []
    for v in candidates:
        values = {**s.best, p.name: round(v, 4)}
        if s.known(values, participants, seeds) is None and v not in fresh:
            fresh.append(round(v, 4))
    if fresh:
        others = {**s.best}
        base = s.settings(others)
        section, _, key = p.key.partition(".")
        base[section].pop(key)
        axis = GridAxis(p.key, tuple(p.setting(v) for v in fresh), "calibrate")
        folder = s.out / "fit" / f"pass{stage + 1}_{p.name}"
        rows, wall, ran = _sweep(s, folder, base, axis, participants, seeds)
        cells = sorted({r["cell"] for r in rows})
        for v, cell in zip(fresh, cells, strict=True):
            mine = [r for r in rows if r["cell"] == cell]
            values = {**s.best, p.name: v}
            s.evaluations.append(_evaluation(stage + 1, values, participants, seeds, mine))
        s.budget.append({"pass": stage + 1, "parameter": p.name, "trials": ran, "wall_s": wall})
    scored = [s.known({**s.best, p.name: round(v, 4)}, participants, seeds) for v in candidates]
    best = min((e for e in scored if e is not None), key=lambda e: e["loss"])
    s.best = dict(best["values"])
    _save(s)
    print(
        f"pass {stage + 1} {p.name}: "
        + ", ".join(f"{e['values'][p.name]:g} -> {e['loss']:.2f}" for e in scored if e)
        + f"; best {s.best[p.name]:g}",
        flush=True,
    )


def _evaluation(
    stage: int,
    values: dict[str, float],
    participants: int,
    seeds: tuple[int, ...],
    rows: list[dict[str, Any]],
) -> dict[str, Any]:
    return {
        "pass": stage,
        "values": dict(values),
        "participants": participants,
        "seeds": list(seeds),
        "loss": loss(rows),
        "terms": loss_terms(rows),
        "figures": {r: condition_figures(rows, r) for r in ("icmpc", "vanilla")},
    }


def _save(s: Search) -> None:
    doc = {"best": s.best, "evaluations": s.evaluations, "budget": s.budget}
    tmp = s.out / "calibration.json.tmp"
    tmp.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    tmp.replace(s.out / "calibration.json")


def fit(s: Search, passes: int = 2) -> None:
    """The passes of coordinate descent (`passes` 1 stops after the first)."""
    s.best = {p.name: p.values[len(p.values) // 2] for p in PARAMETERS}
    for p in PARAMETERS:
        coordinate_step(s, 0, p, list(p.values))
    if passes < 2:
        return
    for p in PARAMETERS:
        b = s.best[p.name]
        coordinate_step(s, 1, p, [b - p.step, b, b + p.step])


def check(s: Search, vrnn: bool, folder: str = "check") -> list[dict[str, Any]]:
    """The best population on the held-out seeds (and VRNN's prediction): the trial rows."""
    robots = ("icmpc", "vanilla", "vrnn") if vrnn else ("icmpc", "vanilla")
    p = PARAMETERS[0]
    base = s.settings(s.best)
    axis = GridAxis(p.key, (base["population"].pop(p.key.partition(".")[2]),), "calibrate")
    rows, wall, ran = _sweep(s, s.out / folder, base, axis, CHECK_PARTICIPANTS, CHECK_SEEDS, robots)
    if ran:
        s.budget.append({"pass": folder, "parameter": "", "trials": ran, "wall_s": wall})
    _save(s)
    return rows


def vrnn_available() -> bool:
    """Whether the VRNN checkpoint can be found (COTRANSPORT_VRNN_CHECKPOINT or the default)."""
    from agents.vrnn.settings import VrnnConfig, checkpoint_path

    try:
        path, _ = checkpoint_path(VrnnConfig())
    except Exception:  # noqa: BLE001 - any reason it cannot be named: no VRNN condition
        return False
    return path.is_file()


def main() -> int:
    """Fit, check, report."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="the calibration's folder")
    ap.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    ap.add_argument("--resume", action="store_true", help="continue a calibration in --out")
    ap.add_argument("--report-only", action="store_true", help="rewrite the report from --out")
    ap.add_argument("--engine", default="local", help="local (default) or ray")
    ap.add_argument("--no-vrnn", action="store_true", help="leave the VRNN prediction out")
    ap.add_argument(
        "--passes", type=int, choices=(1, 2), default=2, help="passes of the search (default 2)"
    )
    ap.add_argument(
        "--quick", action="store_true", help="a smoke run: 2 participants, 2 held-out seeds"
    )
    ap.add_argument(
        "--no-safety-check",
        action="store_true",
        help="skip the held-out seeds with this project's safety layer on",
    )
    args = ap.parse_args()
    if args.quick:
        global PASSES, CHECK_SEEDS, CHECK_PARTICIPANTS
        PASSES, CHECK_SEEDS, CHECK_PARTICIPANTS = ((2, (100,)), (2, (101,))), (10, 11), 2
    from sandbox.simstudy.calibration_report import write_report
    from sandbox.simstudy.engine import make_engine

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    s = Search(out, args.jobs, args.resume or args.report_only)
    if (out / "calibration.json").exists():
        doc = json.loads((out / "calibration.json").read_text(encoding="utf-8"))
        s.best, s.evaluations, s.budget = doc["best"], doc["evaluations"], doc["budget"]
    engine = make_engine(args.engine)
    s.engine = engine.start() if engine is not None else None
    t0 = time.perf_counter()
    try:
        if not args.report_only:
            if not args.resume:
                s.best, s.evaluations, s.budget = {}, [], []
            fit(s, args.passes)
        rows = check(s, vrnn=not args.no_vrnn and vrnn_available())
        safe: list[dict[str, Any]] = []
        if not args.no_safety_check:
            s.safety = True
            safe = check(s, vrnn=False, folder="check_safety")
            s.safety = False
    finally:
        if s.engine is not None:
            s.engine.stop()
    write_report(out, s.best, s.evaluations, s.budget, rows, CHECK_SEEDS, CHECK_PARTICIPANTS, safe)
    print(f"calibration in {time.perf_counter() - t0:.0f} s; report: {out / 'report.md'}")
    print((out / "table.md").read_text(encoding="utf-8"))
    return 0


if __name__ == "__main__":
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    sys.exit(main())
