"""Writing a study's outputs, the same way for a simulated study and a pilot: `summary.json`,
`report.md`, and the two figures (the stick-path density per condition, the mean entropy over
time), from the trial rows.

The numbers come from `sandbox.analysis.report`, the figures from `sandbox.analysis.plots`; a
simulated study (`sandbox.simstudy.writeup`) and a pilot (`sandbox.pilot.analyze`) each say only
what their report's head and sections hold.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from sandbox.analysis.report import write_json
from sandbox.analysis.rows import TrialRow
from scenes.model import Scene
from scenes.recorded import scene_from_record

__all__ = ["first_scene", "study_figures", "write_outputs"]


def first_scene(rows: Sequence[TrialRow]) -> Scene | None:
    """The scene of the first row whose recording is still there (None when none is)."""
    for r in rows:
        rec = r.get("recording")
        if rec and (Path(rec) / "meta.json").exists():
            meta = json.loads((Path(rec) / "meta.json").read_text(encoding="utf-8"))
            return scene_from_record(meta, str(Path(rec) / "meta.json"))
    return None


def study_figures(
    rows: Sequence[TrialRow], conditions: Mapping[str, str], out: Path
) -> dict[str, str]:
    """Draw trajectories.png (when a recording gives the scene) and entropy.png into `out`.

    Args:
        rows: the trials; those with a `series` and a `robot` in `conditions` are drawn.
        conditions: each row's `robot` value -> the condition's label (one panel or line each).

    Returns:
        `{figure name: file name}`.
    """
    from sandbox.analysis import plots

    paths: dict[str, list[np.ndarray]] = {name: [] for name in conditions.values()}
    binned: dict[str, list[np.ndarray]] = {name: [] for name in conditions.values()}
    for r in rows:
        s, robot = r.get("series"), r.get("robot")
        if not s or robot is None or robot not in conditions:
            continue
        name = conditions[robot]
        paths[name].append(np.asarray(s["stick_xy"], float).reshape(-1, 2))
        entropy = [math.nan if x is None else x for x in s["entropy_binned"]]
        binned[name].append(np.array(entropy, dtype=float))
    figures = {}
    scene = first_scene(rows)
    if scene is not None:
        figures["trajectories"] = plots.trajectory_density(
            scene, paths, out / "trajectories.png"
        ).name
    figures["entropy"] = plots.entropy_over_time(binned, out / "entropy.png").name
    return figures


def write_outputs(
    out: Path, summary: dict[str, Any], report_lines: Callable[[dict[str, Any]], list[str]]
) -> dict[str, Any]:
    """Write `summary.json` (NaN as null) and `report.md` (`report_lines` of the summary as
    written) into `out`; returns the summary as written."""
    write_json(out / "summary.json", summary)
    written = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    (out / "report.md").write_text("\n".join(report_lines(written)) + "\n", encoding="utf-8")
    return written
