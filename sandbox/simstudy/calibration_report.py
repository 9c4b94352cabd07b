"""The calibration's report: paper vs simulated for each figure of Table 1 on the held-out seeds,
with the spread over seeds and confidence intervals, the significance pattern of the paper's
tests against the simulated one, VRNN as an out-of-sample prediction, the failures, and the
budget (`report.md`, `table.md`, `calibration.png`, `check.json`).

The figures, their intervals and the tables are `sandbox.simstudy.calibration_tables`'s.
"""

import json
import math
from collections import Counter
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from sandbox.simstudy.calibration import PARAMETERS, TARGETS
from sandbox.simstudy.calibration_tables import (
    FIGURES,
    Rows,
    failures_md,
    paper_interval,
    seed_figures,
    significance,
    significance_md,
    sim_summary,
    table_md,
    within,
)

__all__ = ["seed_figures", "write_report"]


def figure(path: Path, summaries: Mapping[str, Mapping[str, Any]], robots: Sequence[str]) -> None:
    """calibration.png: per figure, the paper's value and interval beside the simulated one."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    targets = [t for t in TARGETS if t.robot in robots]
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8))
    for ax, (name, title, _) in zip(axes, FIGURES, strict=True):
        for i, t in enumerate(targets):
            paper = {"success": t.success, "time": t.time, "accel": t.accel}[name]
            lo, hi = paper_interval(t, name)
            ax.errorbar(
                i - 0.15,
                paper,
                yerr=[[paper - lo], [hi - paper]],
                fmt="s",
                color="black",
                capsize=4,
                label="paper" if i == 0 else None,
            )
            s = summaries[t.robot]
            v, ci = s["pooled"][name], s[name]["ci"]
            color = "tab:blue" if t.fitted else "tab:orange"
            if all(math.isfinite(x) for x in ci):
                ax.errorbar(
                    i + 0.15,
                    v,
                    yerr=[[max(0.0, v - ci[0])], [max(0.0, ci[1] - v)]],
                    fmt="o",
                    color=color,
                    capsize=4,
                    label=("simulated (fitted)" if t.fitted else "simulated (predicted)")
                    if i in (0, 2)
                    else None,
                )
            seeds = [f[name] for f in s["per_seed"]]
            ax.scatter([i + 0.3] * len(seeds), seeds, s=10, color=color, alpha=0.6)
        ax.set_xticks(range(len(targets)), [t.label for t in targets])
        ax.set_title(title)
        ax.grid(axis="y", alpha=0.3)
    axes[0].legend(fontsize=8, loc="lower left")
    fig.suptitle(
        "Paper (95 % interval) vs simulated (held-out seeds: pooled, 95 % t interval, each seed)"
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_report(
    out: Path,
    best: Mapping[str, float],
    evaluations: Sequence[Mapping[str, Any]],
    budget: Sequence[Mapping[str, Any]],
    rows: Rows,
    seeds: Sequence[int],
    participants: int,
    with_safety: Rows = (),
) -> None:
    """report.md, table.md, calibration.png and check.json in `out`; `with_safety`, the
    held-out trials run again with this project's safety layer, get a table of their own."""
    robots = [t.robot for t in TARGETS if any(r["robot"] == t.robot for r in rows)]
    summaries = {r: sim_summary(rows, r, seeds) for r in robots}
    sig = significance(rows, robots, seeds, participants)
    table = table_md(summaries, robots)
    (out / "table.md").write_text("\n".join(table) + "\n", encoding="utf-8")
    figure(out / "calibration.png", summaries, robots)
    doc = {"best": dict(best), "summaries": summaries, "significance": sig, "budget": list(budget)}
    (out / "check.json").write_text(
        json.dumps(doc, indent=1, default=float) + "\n", encoding="utf-8"
    )
    lines = _report_lines(best, evaluations, budget, rows, seeds, participants, robots, summaries)
    if with_safety:
        safe_robots = [r for r in robots if any(x["robot"] == r for x in with_safety)]
        safe = {r: sim_summary(with_safety, r, seeds) for r in safe_robots}
        lines += [
            "",
            "## The same held-out seeds with this project's safety layer",
            "",
            "The study's robots ran the released nodes, which have no geofence; the table above "
            "ran them so (`safety.enabled = false`). With the safety layer on, as `main.py "
            "study` runs by default, a base that leaves the marked floor is held at its edge:",
            "",
            *table_md(safe, safe_robots),
            "",
            *failures_md(with_safety, safe_robots),
        ]
    lines += ["", "## The significance pattern", ""] + significance_md(sig, robots)
    lines += ["", "## Failures and passing sides (held-out seeds)", ""] + failures_md(rows, robots)
    lines += ["", "## Where the model of people still fails", ""] + gaps(
        summaries, sig, rows, robots
    )
    (out / "report.md").write_text("\n".join(lines) + "\n", encoding="utf-8")


def _report_lines(
    best: Mapping[str, float],
    evaluations: Sequence[Mapping[str, Any]],
    budget: Sequence[Mapping[str, Any]],
    rows: Rows,
    seeds: Sequence[int],
    participants: int,
    robots: Sequence[str],
    summaries: Mapping[str, Any],
) -> list[str]:
    trials = sum(int(b["trials"]) for b in budget)
    wall = sum(float(b["wall_s"]) for b in budget)
    fitted = [t.label for t in TARGETS if t.fitted]
    setting = {p.name: p.setting(best[p.name]) for p in PARAMETERS if p.name in best}
    lines = [
        "# Calibration of the simulated population",
        "",
        "Fitted: the six figures of "
        + " and ".join(fitted)
        + " (success, completion time, acceleration; `sandbox/simstudy/calibration.py` holds "
        "the targets and the loss). Predicted, never fitted: VRNN's three figures, every "
        "standard deviation, the significance pattern, the passing sides and failure kinds.",
        "",
        f"Held-out check: study seeds {', '.join(map(str, seeds))} (never seen by the fit), "
        f"{participants} participants each, {len(rows)} trials. Best population: "
        + ", ".join(f"`population.{k}` = {v}" for k, v in setting.items())
        + ".",
        "",
        f"Budget: {trials} trials in {wall / 60:.0f} min of wall time ({len(evaluations)} "
        "candidate evaluations): "
        + "; ".join(
            f"pass {b['pass']}{' ' + b['parameter'] if b['parameter'] else ''}: "
            f"{b['trials']} trials, {b['wall_s']:.0f} s"
            for b in budget
        )
        + ".",
        "",
        "## Table 1: paper vs simulated",
        "",
        "Paper: value [95 % interval]. Simulated: pooled over the held-out seeds (✓ / ✗: within / "
        "outside the acceptance tolerance: 5 points of success for IC-MPC, 7 for Vanilla-MPC, "
        "2.5 s, 0.12 m/s²), the range over seeds and the 95 % t interval over them.",
        "",
        *table_md(summaries, robots),
        "",
        "![calibration](calibration.png)",
        "",
        "## The search",
        "",
        "| Pass | Participants | Seeds | " + " | ".join(p.name for p in PARAMETERS) + " | Loss |",
        "|---" * (4 + len(PARAMETERS)) + "|",
    ]
    for e in evaluations:
        pass_no = e.get("pass", "–")
        vals = " | ".join(f"{e['values'][p.name]:g}" for p in PARAMETERS)
        lines.append(
            f"| {pass_no} | {e['participants']} | {','.join(map(str, e['seeds']))} | {vals} | "
            f"{e['loss']:.2f} |"
        )
    return lines


def gaps(
    summaries: Mapping[str, Any], sig: Mapping[str, Any], rows: Rows, robots: Sequence[str]
) -> list[str]:
    """The figures outside their tolerance and the patterns that differ, said plainly."""
    out = []
    for t in TARGETS:
        if t.robot not in summaries:
            continue
        s = summaries[t.robot]["pooled"]
        for name, title, digits in FIGURES:
            paper = {"success": t.success, "time": t.time, "accel": t.accel}[name]
            ok = within(t, name, s[name])
            if ok is False:
                out.append(
                    f"* {t.label}: {title.lower()} {s[name]:.{digits}f} against the paper's "
                    f"{paper:.{digits}f}, outside the tolerance."
                )
            elif ok is None and math.isfinite(s[name]):
                lo, hi = paper_interval(t, name)
                where = "inside" if lo <= s[name] <= hi else "outside"
                out.append(
                    f"* {t.label} (predicted): {title.lower()} {s[name]:.{digits}f} against "
                    f"the paper's {paper:.{digits}f}, {where} its 95 % interval."
                )
    for t in TARGETS:
        if t.robot in summaries:
            s = summaries[t.robot]
            for name, paper in (("time_sd", t.time_sd), ("accel_sd", t.accel_sd)):
                if math.isfinite(s[name]) and not 0.5 * paper <= s[name] <= 2.0 * paper:
                    out.append(
                        f"* {t.label}: the spread over trials ({name}) is {s[name]:.2f} "
                        f"against the paper's {paper:.2f} (more than a factor of 2 off)."
                    )
    n = len(sig)
    for key, title, paper_sig in (
        ("completion_time_s", "completion time", False),
        ("accel_mps2", "acceleration", False),
    ):
        k = sum(
            1
            for s in sig.values()
            if isinstance(s[key].get("IC-MPC − Vanilla-MPC"), float)
            and s[key]["IC-MPC − Vanilla-MPC"] < 0.05
        )
        if k > n // 2 and not paper_sig:
            out.append(
                f"* IC-MPC vs Vanilla-MPC differ significantly in {title} at {k} of {n} seeds; "
                "the paper found no difference."
            )
    ic_sides = Counter(r["side"] for r in rows if r["robot"] == "icmpc" and r["success"])
    total = sum(ic_sides.values())
    if total and max(ic_sides.get("left", 0), ic_sides.get("right", 0)) > 0.7 * total:
        out.append(
            f"* IC-MPC's passes are {ic_sides.get('left', 0)} left to {ic_sides.get('right', 0)} "
            'right; the paper saw "an almost uniform split between right and left".'
        )
    return out or ["* Every fitted figure is within its tolerance and no pattern differs."]
