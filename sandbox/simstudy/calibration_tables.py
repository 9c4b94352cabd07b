"""The calibration's figures and tables: paper intervals, the simulated figures pooled over the
held-out seeds with their spread and t intervals, the significance pattern of the paper's tests,
failures and passing sides, as markdown lines (`sandbox.simstudy.calibration_report` writes them).

Intervals: the simulated figure is pooled over the held-out seeds' trials; its 95 % interval is
a t interval (4 df for 5 seeds) over the seeds' own figures, each seed a study of 24 new
participants. The paper's intervals are a Wilson interval for its success rate (72 trials) and
mean ± 1.96 sd / sqrt(n) over its successful trials for time and acceleration.
"""

import math
from collections import Counter
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from sandbox.analysis.report import tests
from sandbox.simstudy.calibration import (
    PAPER_TRIALS,
    TARGETS,
    TOL_ACCEL,
    TOL_TIME,
    Target,
    condition_figures,
)

__all__ = [
    "FIGURES",
    "Rows",
    "failures_md",
    "label_of",
    "paper_interval",
    "seed_figures",
    "significance",
    "significance_md",
    "sim_summary",
    "table_md",
    "within",
]

T_975 = {1: 12.71, 2: 4.30, 3: 3.18, 4: 2.78, 5: 2.57, 6: 2.45, 7: 2.36, 8: 2.31, 9: 2.26}
FIGURES: tuple[tuple[str, str, int], ...] = (
    ("success", "Success rate (%)", 1),
    ("time", "Completion time (s)", 2),
    ("accel", "Acceleration (m/s²)", 2),
)
Rows = Sequence[Mapping[str, Any]]


def _wilson(p: float, n: int) -> tuple[float, float]:
    z = 1.96
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return 100.0 * (centre - half), 100.0 * (centre + half)


def paper_interval(t: Target, name: str) -> tuple[float, float]:
    """The paper's 95 % interval of one figure (module docstring)."""
    if name == "success":
        return _wilson(t.success / 100.0, PAPER_TRIALS)
    n_ok = max(1, round(PAPER_TRIALS * t.success / 100.0))
    mean, sd = (t.time, t.time_sd) if name == "time" else (t.accel, t.accel_sd)
    half = 1.96 * sd / math.sqrt(n_ok)
    return mean - half, mean + half


def seed_figures(rows: Rows, robot: str, seeds: Sequence[int]) -> list[dict[str, float]]:
    """`condition_figures` of `robot` per study seed."""
    return [condition_figures([r for r in rows if r["study_seed"] == s], robot) for s in seeds]


def sim_summary(rows: Rows, robot: str, seeds: Sequence[int]) -> dict[str, Any]:
    """Pooled figures, per-seed figures, their range and 95 % t interval, and sds over trials."""
    pooled = condition_figures(rows, robot)
    per = seed_figures(rows, robot, seeds)
    out: dict[str, Any] = {"pooled": pooled, "per_seed": per}
    for name, _, _ in FIGURES:
        v = np.array([f[name] for f in per], dtype=float)
        v = v[np.isfinite(v)]
        if v.size > 1:
            half = T_975.get(v.size - 1, 1.96) * float(v.std(ddof=1)) / math.sqrt(v.size)
            lo, hi = max(0.0, float(v.mean() - half)), float(v.mean() + half)
            if name == "success":  # a share lies in [0, 100] %
                hi = min(100.0, hi)
            out[name] = {"min": float(v.min()), "max": float(v.max()), "ci": [lo, hi]}
        else:
            out[name] = {"min": math.nan, "max": math.nan, "ci": [math.nan, math.nan]}
    ok = [r for r in rows if r["robot"] == robot and r["success"]]
    for name, key in (("time_sd", "completion_time_s"), ("accel_sd", "accel_mps2")):
        v = np.array([r[key] for r in ok], dtype=float)
        v = v[np.isfinite(v)]
        out[name] = float(v.std(ddof=1)) if v.size > 1 else math.nan
    return out


def within(t: Target, name: str, value: float) -> bool | None:
    """Whether a simulated figure meets the acceptance tolerance (None: no tolerance)."""
    if not t.fitted or not math.isfinite(value):
        return None if not t.fitted else False
    target, tol = {
        "success": (t.success, t.tol_success),
        "time": (t.time, TOL_TIME),
        "accel": (t.accel, TOL_ACCEL),
    }[name]
    return abs(value - target) <= tol


def table_md(summaries: Mapping[str, Mapping[str, Any]], robots: Sequence[str]) -> list[str]:
    """The Table-1 comparison as markdown lines."""
    targets = [t for t in TARGETS if t.robot in robots]
    head = "| Figure | " + " | ".join(f"{t.label} paper | {t.label} simulated" for t in targets)
    lines = [head + " |", "|---" * (1 + 2 * len(targets)) + "|"]
    for name, title, digits in FIGURES:
        cells = []
        for t in targets:
            s = summaries[t.robot]
            paper = {"success": t.success, "time": t.time, "accel": t.accel}[name]
            lo, hi = paper_interval(t, name)
            v, spread = s["pooled"][name], s[name]
            ok = within(t, name, v)
            mark = "" if ok is None else (" ✓" if ok else " ✗")
            cells.append(f"{paper:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]")
            cells.append(
                f"**{v:.{digits}f}**{mark} (seeds {spread['min']:.{digits}f}–"
                f"{spread['max']:.{digits}f}; 95 % CI {spread['ci'][0]:.{digits}f}–"
                f"{spread['ci'][1]:.{digits}f})"
            )
        lines.append(f"| {title} | " + " | ".join(cells) + " |")
    for name, title in (
        ("time_sd", "sd of completion time (s)"),
        ("accel_sd", "sd of acceleration (m/s²)"),
    ):
        cells = []
        for t in targets:
            paper = t.time_sd if name == "time_sd" else t.accel_sd
            cells += [f"{paper:.2f}", f"{summaries[t.robot][name]:.2f}"]
        lines.append(f"| {title} | " + " | ".join(cells) + " |")
    return lines


def significance(rows: Rows, robots: Sequence[str], seeds: Sequence[int], n: int) -> dict[str, Any]:
    """Per held-out seed, the study's tests (`sandbox.analysis.report.tests`): Friedman p and
    the pairwise Holm p of success, completion time and acceleration."""
    out: dict[str, Any] = {}
    for s in seeds:
        mine = [dict(r) for r in rows if r["study_seed"] == s]
        t = tests(mine, list(robots), n)  # type: ignore[arg-type]
        out[str(s)] = {
            key: {
                "friedman": t[key]["friedman"]["p"],
                **{f"{p['a']} − {p['b']}": p["p_holm"] for p in t[key]["pairwise"]},
                **{f"d {p['a']} − {p['b']}": p["mean_diff"] for p in t[key]["pairwise"]},
            }
            for key in ("success", "completion_time_s", "accel_mps2")
        }
    return out


def _p(p: Any) -> str:
    if p is None or not isinstance(p, float) or not math.isfinite(p):
        return "–"
    return "< 0.001" if p < 0.001 else f"{p:.3f}"


def significance_md(sig: Mapping[str, Any], robots: Sequence[str]) -> list[str]:
    """The significance pattern per seed, beside the paper's."""
    pairs = ["IC-MPC − Vanilla-MPC"] + (["IC-MPC − VRNN"] if "vrnn" in robots else [])
    lines = [
        "| Test | Paper | " + " | ".join(f"seed {s}" for s in sig) + " | p < 0.05 |",
        "|---" * (3 + len(sig)) + "|",
    ]
    paper = {
        ("success", "IC-MPC − Vanilla-MPC"): "no test; IC-MPC higher (98.6 vs 88.9 %)",
        ("completion_time_s", "IC-MPC − Vanilla-MPC"): "p = 0.17 (no difference)",
        ("completion_time_s", "IC-MPC − VRNN"): "p < 0.001 (IC-MPC slower)",
        ("completion_time_s", "friedman"): "χ²(2) = 20.61, p < 0.001",
        ("accel_mps2", "friedman"): "χ²(2) = 3.73, p = 0.15 (no effect)",
        ("accel_mps2", "IC-MPC − Vanilla-MPC"): "not reported (no effect)",
        ("success", "IC-MPC − VRNN"): "no test; IC-MPC higher (98.6 vs 51.4 %)",
        ("accel_mps2", "IC-MPC − VRNN"): "not reported (no effect)",
    }
    names = {
        "success": "Success",
        "completion_time_s": "Completion time",
        "accel_mps2": "Acceleration",
    }
    for key in ("success", "completion_time_s", "accel_mps2"):
        for test in (["friedman"] if len(robots) > 2 else []) + pairs:
            cells, signif = [], 0
            for s in sig:
                p = sig[s][key].get(test)
                d = sig[s][key].get(f"d {test}")
                sign = "" if d is None or test == "friedman" else (" (+)" if d > 0 else " (−)")
                cells.append(_p(p) + (sign if isinstance(p, float) and p < 0.05 else ""))
                signif += int(isinstance(p, float) and p < 0.05)
            label = "Friedman" if test == "friedman" else test
            lines.append(
                f"| {names[key]}: {label} | {paper.get((key, test), '–')} | "
                + " | ".join(cells)
                + f" | {signif} of {len(sig)} |"
            )
    return lines


def failures_md(rows: Rows, robots: Sequence[str]) -> list[str]:
    """Failures by condition, start and outcome; passing sides of the successes."""
    lines = [
        "| Condition | Start | Successes | Failures (outcome: count) | Sides of the successes |"
    ]
    lines.append("|---|---|---|---|---|")
    for robot in robots:
        for start in sorted({r["start"] for r in rows}, key=["side", "behind", "front"].index):
            mine = [r for r in rows if r["robot"] == robot and r["start"] == start]
            bad = Counter(r["outcome"] for r in mine if not r["success"])
            sides = Counter(r["side"] or "none" for r in mine if r["success"])
            lines.append(
                f"| {label_of(robot)} | {start} | {sum(r['success'] for r in mine)}/{len(mine)} | "
                + (", ".join(f"{k}: {v}" for k, v in bad.most_common()) or "–")
                + " | "
                + ", ".join(f"{k}: {v}" for k, v in sides.most_common())
                + " |"
            )
    return lines


def label_of(robot: str) -> str:
    """A condition's name in the paper (`IC-MPC`), else the robot spec."""
    return next((t.label for t in TARGETS if t.robot == robot), robot)
