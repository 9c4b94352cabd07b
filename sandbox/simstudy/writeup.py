"""Write a simulated study's outputs: summary.json, report.md and the two figures.

The numbers come from `sandbox.analysis.report` (the same tables a pilot analysis prints), the
figures from `sandbox.analysis.plots`.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from sandbox.analysis.report import breakdown_md, label, summarise, table_md, tests_md, write_json


def write_study(run: Any, out: str | Path, *, notes: Sequence[str] = ()) -> dict[str, Any]:
    """Write summary.json, report.md, trajectories.png and entropy.png for a `StudyRun`.

    Returns the summary dict. `notes` are extra markdown paragraphs (e.g. the population).
    """
    from sandbox.analysis import plots
    from scenes.recorded import scene_from_record

    out = Path(out)
    cfg = run.config
    robots = list(cfg.robots)
    summary = summarise(run.rows, robots, cfg.participants)
    paths: dict[str, list[np.ndarray]] = {label(r): [] for r in robots}
    binned: dict[str, list[np.ndarray]] = {label(r): [] for r in robots}
    for r in run.rows:
        s = r.get("series")
        if not s or r.get("robot") not in robots:
            continue
        paths[label(r["robot"])].append(np.asarray(s["stick_xy"], float).reshape(-1, 2))
        binned[label(r["robot"])].append(
            np.array([math.nan if x is None else x for x in s["entropy_binned"]])
        )
    scene = _scene(run, scene_from_record)
    figures = {}
    if scene is not None:
        figures["trajectories"] = str(
            plots.trajectory_density(scene, paths, out / "trajectories.png").name
        )
    figures["entropy"] = str(plots.entropy_over_time(binned, out / "entropy.png").name)
    rate = run.ran / run.run_wall_s if run.run_wall_s > 0 and run.ran else None
    timing = {
        "trials_run": run.ran,
        "trials_skipped": run.skipped,
        "jobs": run.jobs,
        "run_wall_s": run.run_wall_s,
        "trials_per_s": rate,
        "total_wall_s": run.total_wall_s,
    }
    summary = {
        "study": {**_cfg(cfg), "starts": list(run.starts)},
        "timing": timing,
        **summary,
        "figures": figures,
        "trials": [{k: v for k, v in r.items() if k != "series"} for r in run.rows],
    }
    write_json(out / "summary.json", summary)
    (out / "report.md").write_text(
        "\n".join(_report_lines(summary, notes)) + "\n", encoding="utf-8"
    )
    return summary


def _cfg(cfg: Any) -> dict[str, Any]:
    from sandbox.simstudy.study import config_json

    return config_json(cfg)


def _scene(run: Any, scene_from_record: Any) -> Any:
    for r in run.rows:
        rec = r.get("recording")
        if rec and (Path(rec) / "meta.json").exists():
            return scene_from_record(
                json.loads((Path(rec) / "meta.json").read_text(encoding="utf-8"))
            )
    return None


def _report_lines(summary: dict[str, Any], notes: Sequence[str]) -> list[str]:
    s, t = summary["study"], summary["timing"]
    n_trials = len(summary["trials"])
    rate = "–" if t["trials_per_s"] is None else f"{t['trials_per_s']:.2f}"
    lines = [
        f"# Simulated study: {', '.join(label(r) for r in s['robots'])} on `{s['scene']}`",
        "",
        f"{s['participants']} simulated participants (`--human {s['human']}`), seed {s['seed']}; "
        f"each meets every condition in a counterbalanced order (permutation k mod n!), "
        f"{len(s['starts'])} trials per condition from the starts {', '.join(s['starts'])} in that "
        f"order; {n_trials} trials, max {s['max_time']:g} s each.",
        f"This run: {t['trials_run']} trials run ({t['trials_skipped']} already finished), "
        f"{t['run_wall_s']:.1f} s on {t['jobs']} job(s), {rate} trials/s.",
        "",
        "## Objective metrics",
        "",
        *table_md(summary),
        "",
        "Successes by start configuration and by participant:",
        "",
        *breakdown_md(summary),
        "## Tests",
        "",
        *tests_md(summary),
        "",
        "## Figures",
        "",
    ]
    for name, file in summary["figures"].items():
        lines.append(f"![{name}]({file})")
    for note in notes:
        lines += ["", note]
    return lines
