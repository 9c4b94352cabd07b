"""Run a parameter sweep: one full simulated study per grid cell and study seed.

Folder layout of DIR:
  sweep.json                 the sweep's arguments, its cells and the starts (written first)
  trials.csv                 one row per trial (`sandbox.simstudy.sweep_csv`), appended as
                             trials finish, rewritten in plan order at the end
  cells/CELL/sSEED/KEY/      the run directory of each trial (KEY as in a study's plan)
  cells/CELL/sSEED/_interrupted/  partial recordings of trials cut short, kept, never reused
  sweep.md, summary.json, success.png, completion_time.png, acceleration.png, entropy.png

Trials that are the same in several cells (a trial reads only its own robot's section, see
`sandbox.simstudy.sweep_config`) run once: the recording is written for the first cell that
needs it and hard-linked (copied where links are not possible) into the others, and each cell
gets its row. A trial is done when trials.csv has its row (an "error" row is run again on
`--resume`); `--resume` runs the others, so a killed sweep loses at most the trials in flight.
"""

from __future__ import annotations

import json
import os
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from agents.spec import TrialSpec
from sandbox.analysis import StudyError
from sandbox.simstudy import sweep_csv
from sandbox.simstudy.study import PlannedTrial, StudyConfig, plan_trials, set_aside, spec_for
from sandbox.simstudy.sweep_config import Cell, SweepConfig, cells_of, for_robot

if TYPE_CHECKING:
    from sandbox.analysis.rows import TrialRow
    from sandbox.simstudy.engine import RayEngine

__all__ = ["Member", "Run", "SweepRun", "plan_sweep", "run_sweep", "sweep_json"]

SWEEP_VERSION = 1


@dataclass(frozen=True)
class Member:
    """One trial of one cell: which cell, study seed and planned trial, and its spec."""

    cell: Cell
    study_seed: int
    trial: PlannedTrial
    spec: TrialSpec

    @property
    def dir(self) -> Path:
        """Its run directory."""
        return Path(str(self.spec.out)) / self.trial.key

    @property
    def ident(self) -> tuple[str, str, str]:
        """(cell, study seed, trial key), as trials.csv records them."""
        return self.cell.name, str(self.study_seed), self.trial.key


@dataclass
class Run:
    """One distinct trial and the cells' trials that are it (the first in plan order owns it)."""

    members: list[Member] = field(default_factory=list)


@dataclass
class SweepRun:
    """What `run_sweep` did."""

    config: SweepConfig
    cells: list[Cell]
    starts: tuple[str, ...]
    trials: int  # rows of the sweep (cells x seeds x study trials)
    runs: int  # distinct trials
    ran: int  # distinct trials run now
    run_wall_s: float
    jobs: int
    engine: str
    rows: list[dict[str, str]]  # trials.csv, in plan order


def sweep_json(cfg: SweepConfig) -> dict[str, Any]:
    """The sweep's arguments as sweep.json records them (what `--resume` compares)."""
    s, t = cfg.study, cfg.study.trial
    plain = {
        "scene": t.scene,
        "robots": list(s.robots),
        "participants": s.participants,
        "seeds": list(cfg.seeds),
        "human": t.human,
        "starts": list(s.starts),
        "max_time": t.max_time,
        "overrides": t.overrides,
        "grid": {axis.key: list(axis.values) for axis in cfg.grid},
    }
    return json.loads(json.dumps(plain))


def plan_sweep(
    cfg: SweepConfig, out: Path, starts: tuple[str, ...]
) -> tuple[list[Run], list[Member]]:
    """Every trial of every cell and seed: grouped into distinct runs (in the order of their
    first trial), and in plan order (cell, seed, participant, session position)."""
    runs: dict[str, Run] = {}
    members: list[Member] = []
    for cell in cells_of(cfg):
        trial = cfg.study.trial.but(overrides=cell.overrides(cfg.study.trial.overrides))
        for seed in cfg.seeds:
            study = StudyConfig(trial, cfg.study.robots, cfg.study.participants, seed, starts)
            folder = out / "cells" / cell.name / f"s{seed}"
            for planned in plan_trials(study, starts):
                spec = spec_for(study, planned, folder)
                spec = spec.but(overrides=for_robot(planned.robot, spec.overrides))
                what = (spec.scene, spec.start, spec.robot, spec.human, spec.seed, spec.max_time)
                ident = json.dumps([*what, spec.overrides], sort_keys=True)
                member = Member(cell, seed, planned, spec)
                runs.setdefault(ident, Run()).members.append(member)
                members.append(member)
    return list(runs.values()), members


def _open(cfg: SweepConfig, out: Path, resume: bool) -> tuple[tuple[str, ...], list[str]]:
    """Create DIR (sweep.json, the trials.csv header) or check it on --resume: (starts, header)."""
    from scenes.loader import load_scene

    path, header = out / "sweep.json", sweep_csv.columns([a.key for a in cfg.grid])
    if not resume:
        if path.exists():
            detail = "already holds a sweep; pass --resume to continue it, or choose a new --out"
            raise StudyError.saying(str(out), "sweep.json", detail)
        if (out / "plan.json").exists():
            raise StudyError.saying(str(out), "plan.json", "holds a study; choose a new --out")
        scene = load_scene(cfg.study.trial.scene)
        starts = cfg.study.starts or scene.start_names
        for s in starts:
            scene.start(s)  # fail early, naming the valid starts
        out.mkdir(parents=True, exist_ok=True)
        doc = {
            "version": SWEEP_VERSION,
            "config": sweep_json(cfg),
            "starts": list(starts),
            "cells": [{"name": c.name, "settings": c.settings} for c in cells_of(cfg)],
        }
        tmp = out / "sweep.json.tmp"
        tmp.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
        sweep_csv.rewrite(out / "trials.csv", header, [])
        tmp.replace(path)
        return tuple(starts), header
    return _check_resume(cfg, out, header), header


def _check_resume(cfg: SweepConfig, out: Path, header: list[str]) -> tuple[str, ...]:
    path = out / "sweep.json"
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
        recorded, starts = doc["config"], tuple(doc["starts"])
    except FileNotFoundError:
        what = "no sweep to resume here; run the sweep without --resume"
        if (out / "plan.json").exists():
            what = "holds a study (plan.json), not a sweep"
        raise StudyError.saying(str(out), "sweep.json", what) from None
    except (json.JSONDecodeError, UnicodeDecodeError, KeyError, TypeError) as exc:
        raise StudyError(
            str(path), "(document)", "the sweep.json a sweep writes", str(exc)
        ) from None
    mine = sweep_json(cfg)
    diff = [k for k in mine if recorded.get(k) != mine[k] and k != "grid"]
    grid_a, grid_b = recorded.get("grid") or {}, mine["grid"]
    diff += [
        f"grid {k}" for k in dict.fromkeys([*grid_a, *grid_b]) if grid_a.get(k) != grid_b.get(k)
    ]
    if list(grid_a) != list(grid_b) and not any(d.startswith("grid") for d in diff):
        diff.append("grid order")
    if diff:
        raise StudyError.saying(
            str(path),
            ", ".join(diff),
            "this folder holds another sweep (planned with other values); resume with the same "
            "arguments or choose a new --out",
        )
    got, _ = sweep_csv.read_rows(out / "trials.csv")
    if got and got != header:
        raise StudyError.saying(
            str(out / "trials.csv"), "header", "the columns this sweep writes; choose a new --out"
        )
    if not got:
        sweep_csv.rewrite(out / "trials.csv", header, [])
    return starts


def link_run(src: Path, dst: Path) -> None:
    """The run directory `src` again at `dst`: its files hard-linked (copied where the file
    system cannot link), through a temporary folder renamed into place."""
    tmp = dst.with_name(f".{dst.name}.tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    for f in src.iterdir():
        try:
            os.link(f, tmp / f.name)
        except OSError:
            shutil.copy2(f, tmp / f.name)
    tmp.replace(dst)


def design(m: Member) -> dict[str, Any]:
    """The design columns of a member's row."""
    t = m.trial
    return {
        "cell": m.cell.name,
        **m.cell.settings,
        "study_seed": m.study_seed,
        "participant": t.participant,
        "robot": t.robot,
        "start": t.start,
        "position": t.position,
        "human": t.human,
        "order": list(t.order),
        "seed": t.seed,
    }


def _todo(runs: list[Run], out: Path) -> list[tuple[Run, list[Member]]]:
    """The runs with a member trials.csv has no row for (or an "error" row), their partial
    recordings set aside."""
    _, rows = sweep_csv.read_rows(out / "trials.csv")
    done = {(r["cell"], r["study_seed"], r["key"]) for r in rows if r.get("outcome") != "error"}
    todo = []
    for run in runs:
        missing = [m for m in run.members if m.ident not in done]
        if missing:
            for m in missing:
                shutil.rmtree(m.dir.with_name(f".{m.dir.name}.tmp"), ignore_errors=True)
                set_aside(m.dir, m.dir.parent)
            todo.append((run, missing))
    return todo


def run_sweep(
    cfg: SweepConfig,
    out: str | Path,
    *,
    jobs: int = 1,
    resume: bool = False,
    progress: bool = True,
    engine: RayEngine | None = None,
) -> SweepRun:
    """Plan (or resume) the sweep in `out` and run every trial that has no row yet.

    `cfg` must be checked (`sweep_config.check_sweep`). Raises StudyError: `out` holds another
    sweep or a study, or `--resume` without a sweep.
    """
    from sandbox.simstudy.batch import Progress, TrialJob, run_batch

    out = Path(out)
    starts, header = _open(cfg, out, resume)
    runs, members = plan_sweep(cfg, out, starts)
    todo = _todo(runs, out)
    jobs_list = [TrialJob(missing[0].spec, str(i)) for i, (_, missing) in enumerate(todo)]
    bar = Progress(len(todo)) if progress and todo else None
    csv_path = out / "trials.csv"

    def on_row(row: TrialRow) -> None:
        run, missing = todo[int(row["key"])]
        _record(row, run, missing, out, header, csv_path)
        if bar:
            bar.update(row)

    t0 = time.perf_counter()
    run_batch(jobs_list, jobs, on_row=on_row, engine=engine)
    wall = time.perf_counter() - t0
    rows = _final_rows(members, csv_path, header)
    n = len(members)
    name = "local" if engine is None else engine.name
    return SweepRun(cfg, cells_of(cfg), starts, n, len(runs), len(todo), wall, jobs, name, rows)


def _record(
    row: TrialRow,
    run: Run,
    missing: list[Member],
    out: Path,
    header: list[str],
    csv_path: Path,
) -> None:
    """Link the finished run into its other cells and append one row per cell to trials.csv."""
    rec = row.get("recording")
    if rec:
        for m in missing[1:]:
            link_run(Path(rec), m.dir)
    records = []
    for m in missing:
        rel = m.dir.relative_to(out).as_posix() if rec else None
        member_row = {**row, "key": m.trial.key, "recording": rel, "shared": len(run.members)}
        records.append(sweep_csv.format_row(design(m), member_row, header))
    sweep_csv.append_rows(csv_path, records)


def _final_rows(members: list[Member], csv_path: Path, header: list[str]) -> list[dict[str, str]]:
    """trials.csv rewritten in plan order, one row per trial (the last one written wins)."""
    _, rows = sweep_csv.read_rows(csv_path)
    by_ident = {(r["cell"], r["study_seed"], r["key"]): r for r in rows}
    final = [by_ident[m.ident] for m in members if m.ident in by_ident]
    sweep_csv.rewrite(csv_path, header, final)
    return final
