"""Write a simulated study's outputs: summary.json, report.md and the two figures.

Written by `sandbox.analysis.writer`, as a pilot's analysis is; this module says what the
simulated study's report holds.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from sandbox.analysis.report import breakdown_md, label, summarise, table_md, tests_md
from sandbox.analysis.writer import study_figures, write_outputs


def write_study(run: Any, out: str | Path, *, notes: Sequence[str] = ()) -> dict[str, Any]:
    """Write summary.json, report.md, trajectories.png and entropy.png for a `StudyRun`.

    Returns the summary dict. `notes` are extra markdown paragraphs (e.g. the population).
    """
    out = Path(out)
    cfg = run.config
    robots = list(cfg.robots)
    summary = summarise(run.rows, robots, cfg.participants)
    figures = study_figures(run.rows, {r: label(r) for r in robots}, out)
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
    return write_outputs(out, summary, lambda s: _report_lines(s, notes))


def _cfg(cfg: Any) -> dict[str, Any]:
    from sandbox.simstudy.study import config_json

    return config_json(cfg)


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
