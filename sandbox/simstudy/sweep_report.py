"""A sweep's report from its trials.csv: summary.json, sweep.md and one figure per metric.

Per cell and condition, each metric is first reduced to one value per participant (the mean
of that participant's trials in the condition: the success proportion for success; successful
trials only for completion time and acceleration, as the paper's Table 1), then summarised
over the participants of every study seed together (each seed draws its own participants, so
n = participants × seeds independent people) by the mean and a 95 % Student-t confidence
interval, mean ± t(0.975, n − 1) · sd / √n. The difference between the first condition and each
other one is the paired version: the same interval over each participant's difference, the
pairing that the common random numbers make (the same person on the same day in both).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from sandbox.analysis.report import label, write_json

__all__ = ["METRICS", "interval", "summarise_sweep", "write_sweep_report"]

# metric -> (title, unit, successful trials only, scale for display, figure file)
METRICS: dict[str, tuple[str, str, bool, float, str]] = {
    "success": ("Success rate", "%", False, 100.0, "success.png"),
    "completion_time_s": ("Completion time", "s", True, 1.0, "completion_time.png"),
    "accel_mps2": ("Acceleration", "m/s²", True, 1.0, "acceleration.png"),
    "entropy_mean_bits": ("Mean entropy", "bit", False, 1.0, "entropy.png"),
}
CONFIDENCE = 0.95


def interval(
    values: Sequence[float], bounds: tuple[float, float] = (-math.inf, math.inf)
) -> dict[str, float | int | None]:
    """n, mean and the 95 % Student-t interval [lo, hi] of the finite `values` (None when
    undefined: no value, or one), clipped to `bounds` (a share's interval stays in [0, 1])."""
    from scipy import stats

    v = np.asarray([x for x in values if math.isfinite(x)], dtype=float)
    if v.size == 0:
        return {"n": 0, "mean": None, "lo": None, "hi": None}
    mean = float(v.mean())
    if v.size < 2:
        return {"n": 1, "mean": mean, "lo": None, "hi": None}
    half = float(stats.t.ppf(0.5 + CONFIDENCE / 2, v.size - 1) * v.std(ddof=1) / math.sqrt(v.size))
    lo, hi = max(bounds[0], mean - half), min(bounds[1], mean + half)
    return {"n": int(v.size), "mean": mean, "lo": lo, "hi": hi}


def _value(row: Mapping[str, str], key: str) -> float:
    text = row.get(key, "")
    if key == "success":
        return 1.0 if text == "true" else 0.0
    try:
        return float(text) if text != "" else math.nan
    except ValueError:
        return math.nan


def participant_values(
    rows: Sequence[Mapping[str, str]], key: str
) -> dict[tuple[str, str], dict[tuple[str, str], float]]:
    """`{(cell, robot): {(study seed, participant): mean of key}}` (successful trials only
    where the metric says so)."""
    only_ok = METRICS[key][2]
    acc: dict[tuple[str, str], dict[tuple[str, str], list[float]]] = {}
    for r in rows:
        if only_ok and r.get("success") != "true":
            continue
        x = _value(r, key)
        who = (r["study_seed"], r["participant"])
        acc.setdefault((r["cell"], r["robot"]), {}).setdefault(who, []).append(x)
    out: dict[tuple[str, str], dict[tuple[str, str], float]] = {}
    for group, people in acc.items():
        for who, xs in people.items():
            finite = [x for x in xs if math.isfinite(x)]
            if finite:
                out.setdefault(group, {})[who] = float(np.mean(finite))
    return out


def summarise_sweep(
    rows: Sequence[Mapping[str, str]], cells: Sequence[Any], robots: Sequence[str]
) -> list[dict[str, Any]]:
    """Per cell: its settings, each condition's interval per metric, and the paired
    differences of the first condition against each other one."""
    per = {key: participant_values(rows, key) for key in METRICS}
    out = []
    for cell in cells:
        conditions = {
            r: {
                k: interval(list(per[k].get((cell.name, r), {}).values()), _bounds(k))
                for k in METRICS
            }
            for r in robots
        }
        diffs = {}
        for b in robots[1:]:
            a = robots[0]
            diffs[f"{a} - {b}"] = {
                k: interval(_paired(per[k].get((cell.name, a), {}), per[k].get((cell.name, b), {})))
                for k in METRICS
            }
        out.append(
            {
                "name": cell.name,
                "settings": cell.settings,
                "conditions": conditions,
                "differences": diffs,
            }
        )
    return out


def _bounds(key: str) -> tuple[float, float]:
    """Where a participant's mean of `key` can lie: a success share in [0, 1], the rest >= 0."""
    return (0.0, 1.0) if key == "success" else (0.0, math.inf)


def _paired(a: Mapping[Any, float], b: Mapping[Any, float]) -> list[float]:
    return [a[k] - b[k] for k in a if k in b]


def _fmt(ci: Mapping[str, Any], scale: float) -> str:
    if ci["mean"] is None:
        return "–"
    digits = 1 if scale != 1.0 else 2
    m = f"{scale * ci['mean']:.{digits}f}"
    if ci["lo"] is None:
        return f"{m} (n {ci['n']})"
    return f"{m} [{scale * ci['lo']:.{digits}f}, {scale * ci['hi']:.{digits}f}] (n {ci['n']})"


def write_sweep_report(run: Any, out: str | Path) -> dict[str, Any]:
    """Write summary.json, sweep.md and the figures of a `SweepRun`; returns the summary."""
    from sandbox.simstudy.sweep import sweep_json
    from sandbox.simstudy.sweep_plots import metric_figure

    out = Path(out)
    cfg = run.config
    robots = list(cfg.study.robots)
    cells = summarise_sweep(run.rows, run.cells, robots)
    figures = {}
    for key, (title, unit, _, scale, file) in METRICS.items():
        names = {r: label(r) for r in robots}
        metric_figure(cfg.grid, cells, names, key, f"{title} ({unit})", scale, out / file)
        figures[key] = file
    rate = run.ran / run.run_wall_s if run.ran and run.run_wall_s > 0 else None
    summary = {
        "sweep": sweep_json(cfg),
        "starts": list(run.starts),
        "trials": run.trials,
        "distinct_trials": run.runs,
        "timing": {
            "trials_run": run.ran,
            "run_wall_s": run.run_wall_s,
            "trials_per_s": rate,
            "jobs": run.jobs,
            "engine": run.engine,
        },
        "confidence": CONFIDENCE,
        "cells": cells,
        "figures": figures,
    }
    write_json(out / "summary.json", summary)
    (out / "sweep.md").write_text("\n".join(_md(summary, robots)) + "\n", encoding="utf-8")
    return summary


def _md(s: dict[str, Any], robots: list[str]) -> list[str]:
    c, t = s["sweep"], s["timing"]
    keys = list(c["grid"])
    rate = "–" if t["trials_per_s"] is None else f"{t['trials_per_s']:.2f}"
    grid = "; ".join(f"`{k}` ∈ {{{', '.join(map(str, v))}}}" for k, v in c["grid"].items())
    lines = [
        f"# Sweep: {', '.join(label(r) for r in robots)} on `{c['scene']}`",
        "",
        f"{len(s['cells'])} cells ({grid or 'no grid'}) × study seeds "
        f"{', '.join(map(str, c['seeds']))}; each cell and seed is a full study of "
        f"{c['participants']} simulated participants (`--human {c['human']}`) meeting every "
        f"condition in a counterbalanced order from the starts {', '.join(s['starts'])}, max "
        f"{c['max_time']:g} s per trial. Within a seed every cell meets the same participants "
        f"with the same trial seeds (common random numbers).",
        f"{s['trials']} trials, {s['distinct_trials']} distinct: a trial the grid leaves "
        "unchanged (a robot reads only its own section, so `icmpc.*` does not reach the "
        "vanilla trials) is run once and shared by the cells. "
        f"This run: {t['trials_run']} trials in {t['run_wall_s']:.1f} s on {t['jobs']} "
        f"job(s), engine {t['engine']}, {rate} trials/s. Every trial: `trials.csv`.",
        "",
    ]
    head = ["Cell", *keys, *(label(r) for r in robots)]
    head += [f"{label(r)} − {label(b)}" for r in robots[:1] for b in robots[1:]]
    for key, (title, unit, only_ok, scale, file) in METRICS.items():
        dagger = " (successful trials only)" if only_ok else ""
        lines += [f"## {title} ({unit}){dagger}", "", "| " + " | ".join(head) + " |"]
        lines.append("|---" * len(head) + "|")
        for cell in s["cells"]:
            vals = [cell["settings"][k] for k in keys]
            vals += [_fmt(cell["conditions"][r][key], scale) for r in robots]
            vals += [_fmt(d[key], scale) for d in cell["differences"].values()]
            lines.append("| " + " | ".join(map(str, [cell["name"], *vals])) + " |")
        lines += ["", f"![{title}]({file})", ""]
    lines += [
        "## Method",
        "",
        "Mean [95 % CI] (n participants): one value per participant and condition (the mean "
        "of its trials; the success proportion for success), pooled over the study seeds "
        "(n = participants × seeds); Student-t intervals, mean ± t(0.975, n − 1)·sd/√n. The "
        "difference column is paired: the interval of each participant's difference between "
        "the two conditions.",
    ]
    return lines
