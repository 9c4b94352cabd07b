"""summary.json, report.md and the figures of a simulated (or real) study, from trial rows.

A row is what `sandbox.simstudy.batch.run_job` returns for a trial: its key, `metrics`
(`sandbox.analysis.metrics.trial_metrics`), `series` (stick path and binned entropy) and, for a
study, the participant and condition it belongs to. Trial-level summaries follow the paper's
Table 1 (success over all trials; time and acceleration over successful trials only). The tests
use one value per participant and condition (the mean over that participant's trials in the
condition; successful trials only for time and acceleration; the success proportion for
success), as a within-subject analysis must.
"""

from __future__ import annotations

import json
import math
from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from sandbox.analysis import stats
from sandbox.analysis.rows import TrialRow

LABELS = {
    "icmpc": "IC-MPC",
    "icmpc:paper": "IC-MPC (paper)",
    "vanilla": "Vanilla-MPC",
    "vanilla:paper": "Vanilla-MPC (paper)",
    "vrnn": "VRNN",
    "icmpc:carry": "IC-MPC (carry)",
    "vanilla:carry": "Vanilla-MPC (carry)",
}

# metric key -> (label, unit, successful trials only, lower is better)
METRICS: dict[str, tuple[str, str, bool, bool | None]] = {
    "success": ("Success rate", "%", False, False),
    "completion_time_s": ("Completion time", "s", True, True),
    "accel_mps2": ("Acceleration", "m/s²", True, True),
    "t_low_entropy_s": ("Time to entropy < 0.1 bit", "s", True, True),
    "entropy_mean_bits": ("Mean entropy", "bit", False, True),
    "t_low_entropy_observer_s": ("Time to entropy < 0.1 bit, released inference", "s", True, True),
    "zigzags": ("Zig-zags before the obstacle", "", False, True),
    "path_stick_m": ("Stick path length", "m", True, None),
    "clearance_stick_m": ("Min. stick clearance", "m", False, None),
    "clearance_robot_m": ("Min. robot clearance", "m", False, None),
    "clearance_human_m": ("Min. person clearance", "m", False, None),
}
TESTED = (
    "success",
    "completion_time_s",
    "accel_mps2",
    "t_low_entropy_s",
    "zigzags",
    "path_stick_m",
    "clearance_stick_m",
)


def label(robot: str) -> str:
    """A condition's display name."""
    return LABELS.get(robot, robot)


def value(row: TrialRow, key: str) -> float:
    """A numeric metric of a trial row (success as 0/1), NaN when missing."""
    m = row.get("metrics") or {}
    v = m.get(key, row.get(key))
    if isinstance(v, bool):
        return float(v)
    return float(v) if isinstance(v, int | float) and math.isfinite(v) else math.nan


def _ok(row: TrialRow, key: str) -> bool:
    return not METRICS[key][2] or value(row, "success") == 1.0


def participant_matrix(
    rows: Sequence[TrialRow], robots: Sequence[str], key: str, participants: int
) -> np.ndarray:
    """`(participants, conditions)`: each participant's mean of `key` in each condition."""
    acc: dict[tuple[int, str], list[float]] = {}
    for r in rows:
        if r.get("robot") in robots and _ok(r, key):
            acc.setdefault((r["participant"], r["robot"]), []).append(value(r, key))
    out = np.full((participants, len(robots)), math.nan)
    for (k, robot), vals in acc.items():
        v = [x for x in vals if math.isfinite(x)]
        if v and k < participants:
            out[k, list(robots).index(robot)] = float(np.mean(v))
    return out


NO_PASS = "no pass"  # the trial ended before the stick passed an obstacle


def side_name(side: Any) -> str:
    """The passing side of a trial as the report names it (None: "no pass")."""
    return NO_PASS if side is None else str(side)


def condition_summary(rows: Sequence[TrialRow]) -> dict[str, Any]:
    """Trial-level summary of one condition's rows."""
    n = len(rows)
    succ = sum(value(r, "success") == 1.0 for r in rows)
    out: dict[str, Any] = {
        "trials": n,
        "successes": int(succ),
        "success_rate": succ / n if n else math.nan,
        "outcomes": dict(Counter((r.get("metrics") or r).get("outcome", "error") for r in rows)),
        "sides": dict(Counter(side_name((r.get("metrics") or {}).get("side")) for r in rows)),
    }
    for key in METRICS:
        if key != "success":
            out[key] = stats.describe([value(r, key) for r in rows if _ok(r, key)])
    plan = [value(r, "plan_ms_median") for r in rows]
    p99 = [value(r, "plan_ms_p99") for r in rows]
    misses = [value(r, "deadline_misses") for r in rows]
    out["plan_ms_median"] = float(np.nanmedian(plan)) if np.isfinite(plan).any() else None
    out["plan_ms_p99_max"] = float(np.nanmax(p99)) if np.isfinite(p99).any() else None
    out["deadline_misses"] = int(np.nansum(misses)) if np.isfinite(misses).any() else None
    return out


def tests(rows: Sequence[TrialRow], robots: Sequence[str], participants: int) -> dict:
    """Friedman + Kendall's W and Holm-corrected paired Wilcoxon per tested metric."""
    names = [label(r) for r in robots]
    out = {}
    for key in TESTED:
        m = participant_matrix(rows, robots, key, participants)
        out[key] = {**stats.compare(m, names), "n_complete": int(len(stats.complete_rows(m)))}
    return out


def _clean(x: Any) -> Any:
    if isinstance(x, float):
        return None if not math.isfinite(x) else x
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_clean(v) for v in x]
    return x


def summarise(rows: Sequence[TrialRow], robots: Sequence[str], participants: int) -> dict:
    """The study's summary: per condition and the tests (JSON-ready, NaN as null)."""
    per = {label(r): condition_summary([x for x in rows if x.get("robot") == r]) for r in robots}
    return _clean(
        {
            "conditions": per,
            "breakdown": breakdown(rows, robots),
            "tests": tests(rows, robots, participants),
        }
    )


def breakdown(rows: Sequence[TrialRow], robots: Sequence[str]) -> dict[str, Any]:
    """Success counts by start configuration and, for population participants, by decision
    style and gait: `{"start": {start: {condition: [successes, trials]}}, "person": ...}`."""
    out: dict[str, dict[str, dict[str, list[int]]]] = {"start": {}, "person": {}}
    for r in rows:
        if r.get("robot") not in robots:
            continue
        cond = label(r["robot"])
        ok = int(value(r, "success") == 1.0)
        person = r.get("person") or {}
        groups = [("start", str(r.get("start")))]
        if "kind" in person:
            groups.append(("person", person["kind"]))
        if "hesitant" in person:
            groups.append(("person", "step-and-pause" if person["hesitant"] else "steady"))
        for table, key in groups:
            cell = out[table].setdefault(key, {}).setdefault(cond, [0, 0])
            cell[0] += ok
            cell[1] += 1
    return out


def breakdown_md(summary: dict[str, Any]) -> list[str]:
    """The success breakdown as markdown lines (empty when there is nothing to break down)."""
    b, names = summary.get("breakdown") or {}, list(summary["conditions"])
    lines: list[str] = []
    for table, title in (("start", "Start"), ("person", "Participants")):
        if not b.get(table):
            continue
        lines += [f"| {title} | " + " | ".join(names) + " |", "|---" * (len(names) + 1) + "|"]
        for key, cells in b[table].items():
            row = [f"{cells[n][0]}/{cells[n][1]}" if n in cells else "–" for n in names]
            lines.append(f"| {key} | " + " | ".join(row) + " |")
        lines.append("")
    return lines


def _fmt(d: dict[str, Any], digits: int = 2) -> str:
    if not d or d.get("n", 0) == 0 or d.get("mean") is None:
        return "–"
    sd = d.get("sd")
    sd_txt = "" if sd is None else f" ({sd:.{digits}f})"
    return f"{d['mean']:.{digits}f}{sd_txt}"


def _p(p: float | None) -> str:
    if p is None:
        return "–"
    return "< 0.001" if p < 0.001 else f"{p:.3f}"


def table_md(summary: dict[str, Any]) -> list[str]:
    """The Table-1-style table plus the extra metrics, as markdown lines."""
    conds = summary["conditions"]
    names = list(conds)
    lines = ["| Metric | " + " | ".join(names) + " |", "|---" * (len(names) + 1) + "|"]
    lines.append(
        "| Success rate (%) ↑ | "
        + " | ".join(
            (
                f"{100 * c['success_rate']:.1f} ({c['successes']}/{c['trials']})"
                if c["success_rate"] is not None
                else f"– (0/{c['trials']})"
            )
            for c in conds.values()
        )
        + " |"
    )
    for key, (name, unit, only_ok, lower) in METRICS.items():
        if key == "success":
            continue
        arrow = {True: " ↓", False: " ↑", None: ""}[lower]
        u = f" ({unit})" if unit else ""
        star = " †" if only_ok else ""
        lines.append(
            f"| {name}{u}{arrow}{star} | " + " | ".join(_fmt(c[key]) for c in conds.values()) + " |"
        )
    lines.append(
        "| Passing sides | "
        + " | ".join(
            ", ".join(f"{k}: {v}" for k, v in sorted(c["sides"].items())) for c in conds.values()
        )
        + " |"
    )
    lines.append(
        "| Outcomes | "
        + " | ".join(
            ", ".join(f"{k}: {v}" for k, v in sorted(c["outcomes"].items())) for c in conds.values()
        )
        + " |"
    )
    lines.append(
        "| Planning ms: median / worst p99 / deadline misses | "
        + " | ".join(
            "–"
            if c["plan_ms_median"] is None
            else f"{c['plan_ms_median']:.2f} / {c['plan_ms_p99_max']:.2f} / {c['deadline_misses']}"
            for c in conds.values()
        )
        + " |"
    )
    lines.append("")
    lines.append("Mean (sd) over trials; † successful trials only, as the paper's Table 1.")
    return lines


def tests_md(summary: dict[str, Any]) -> list[str]:
    """The tests as markdown lines."""
    lines = [
        "| Metric | Friedman χ²(df), p | Kendall's W | Pair | Wilcoxon W | p | p (Holm) "
        "| d | d_z | n |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for key, t in summary["tests"].items():
        f = t["friedman"]
        chi = "–" if f["chi2"] is None else f"{f['chi2']:.2f}({f['df']}), {_p(f['p'])}"
        kw = "–" if f["kendall_w"] is None else f"{f['kendall_w']:.2f}"
        if (f["n"] or 0) < stats.MIN_TEST_N:
            chi, kw = stats.too_few(int(f["n"] or 0)), "–"
        name = METRICS[key][0] if key in METRICS else key  # e.g. a questionnaire subscale
        for pr in t["pairwise"] or [None]:
            if pr is None:
                lines.append(f"| {name} | {chi} | {kw} | – | – | – | – | – | – | {f['n']} |")
                continue
            lines.append(f"| {name} | {chi} | {kw} | {pr['a']} − {pr['b']} | {pair_cells(pr)} |")
    lines += [
        "",
        "One value per participant and condition (the mean of its trials; successful trials only "
        "for time, acceleration, time to low entropy and path length; the success proportion for "
        "success); participants missing a condition are left out of that test. With two "
        "conditions the Friedman test is a sign test; the paired Wilcoxon signed-rank test is the "
        "informative one. d = mean difference / √((s_a² + s_b²)/2) (the paper's convention); "
        'd_z = mean difference / sd of the differences. "– (n = …: too few)": fewer pairs '
        f"than a statistic needs to mean anything ({stats.MIN_TEST_N} for the tests, where the "
        f"smallest attainable p first drops below 0.05; {stats.MIN_EFFECT_N} for d).",
    ]
    return lines


def pair_cells(pr: dict[str, Any]) -> str:
    """The Wilcoxon W, p, p (Holm), d, d_z and n cells of one pair, with `stats.too_few` for
    the statistics its n is too small for (see `sandbox.analysis.stats`)."""
    n = int(pr["n"] or 0)

    def num(x: float | None, d: int = 2) -> str:
        return "–" if x is None else f"{x:.{d}f}"

    if n < stats.MIN_TEST_N:
        test = [stats.too_few(n), "–", "–"]
    else:
        test = [num(pr["w"], 1), _p(pr["p"]), _p(pr["p_holm"])]
    effect = ["–", "–"] if n < stats.MIN_EFFECT_N else [num(pr["d"]), num(pr["d_z"])]
    return " | ".join(test + effect + [str(n)])


def pair_text(pr: dict[str, Any]) -> str:
    """One pair's Wilcoxon test as a line of text ("W = 12.0, p = 0.031, n = 8")."""
    n = int(pr["n"] or 0)
    if n < stats.MIN_TEST_N:
        return f"Wilcoxon {stats.too_few(n)}"
    p = "–" if pr["p"] is None else f"{pr['p']:.3g}"
    return f"Wilcoxon W = {pr['w']}, p = {p}, n = {n}"


def write_json(path: Path, data: Any) -> None:
    """Write JSON atomically (NaN written as null)."""
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(_clean(data), indent=1) + "\n", encoding="utf-8")
    tmp.replace(path)
