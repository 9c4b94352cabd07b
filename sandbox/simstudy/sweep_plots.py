"""A sweep's figures (matplotlib, Agg): one metric per cell, with its 95 % intervals.

* one grid axis: a line per condition over the axis's values, the intervals as error bars;
* two axes: a heat map per condition (first axis down, second across), one colour scale for
  every panel, each cell written as `mean ± half-width`;
* none, or three and more: the cells side by side, a marker and error bar per condition.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["metric_figure"]


def _pyplot():  # type: ignore[no-untyped-def]
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _stat(cells: Sequence[Mapping[str, Any]], robot: str, key: str, scale: float) -> np.ndarray:
    """`(n_cells, 3)`: mean, lo, hi of `key` for `robot` per cell (NaN where undefined)."""
    out = np.full((len(cells), 3), np.nan)
    for i, c in enumerate(cells):
        ci = c["conditions"][robot][key]
        for j, name in enumerate(("mean", "lo", "hi")):
            if ci[name] is not None:
                out[i, j] = scale * ci[name]
    return out


def _text(v: Any) -> str:
    return ",".join(map(str, v)) if isinstance(v, list | tuple) else str(v)


def metric_figure(
    grid: Sequence[Any],
    cells: Sequence[Mapping[str, Any]],
    robots: Mapping[str, str],
    key: str,
    ylabel: str,
    scale: float,
    out: str | Path,
) -> Path:
    """Write the figure of metric `key` over the cells to `out` (PNG).

    Args:
        grid: the sweep's `GridAxis`es. cells: `sweep_report.summarise_sweep` entries.
        robots: condition -> label. ylabel: the metric and its unit. scale: display factor.
    """
    plt = _pyplot()
    if len(grid) == 2:
        fig = _heat_maps(plt, grid, cells, robots, key, ylabel, scale)
    else:
        fig, ax = plt.subplots(figsize=(max(5.0, 0.7 * len(cells) + 2.5), 3.8))
        one = len(grid) == 1
        x = np.arange(len(cells), dtype=float)
        ticks = [_text(v) for v in grid[0].values] if one else [c["name"] for c in cells]
        width = 0.5 / max(len(robots), 1)
        for j, (robot, name) in enumerate(robots.items()):
            s = _stat(cells, robot, key, scale)
            shift = 0.0 if one else (j - (len(robots) - 1) / 2) * width
            err = np.abs(np.stack([s[:, 0] - s[:, 1], s[:, 2] - s[:, 0]]))
            ax.errorbar(
                x + shift,
                s[:, 0],
                yerr=np.nan_to_num(err),
                marker="o",
                capsize=3,
                ls="-" if one else "none",
                label=name,
            )
        ax.set_xticks(x, ticks, rotation=0 if one else 60, ha="center" if one else "right")
        ax.set_xlabel(grid[0].key if one else "cell")
        ax.set_ylabel(ylabel)
        ax.legend(fontsize=8)
        ax.set_title(f"{ylabel}: mean and 95 % CI over participants and seeds", fontsize=9)
        fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return Path(out)


def _heat_maps(plt, grid, cells, robots, key, ylabel, scale):  # type: ignore[no-untyped-def]
    rows, cols = grid[0].values, grid[1].values
    maps = {}
    for robot in robots:
        s = _stat(cells, robot, key, scale).reshape(len(rows), len(cols), 3)
        maps[robot] = s
    finite = [m[..., 0][np.isfinite(m[..., 0])] for m in maps.values()]
    vals = np.concatenate(finite) if finite else np.zeros(0)
    lo, hi = (float(vals.min()), float(vals.max())) if vals.size else (0.0, 1.0)
    n = len(robots)
    fig, axes = plt.subplots(
        1,
        n,
        figsize=(1.3 * len(cols) * n + 1.8, 0.75 * len(rows) + 2.0),
        squeeze=False,
        layout="constrained",
    )
    for ax, (robot, name) in zip(axes[0], robots.items(), strict=True):
        m = maps[robot]
        im = ax.imshow(
            m[..., 0], cmap="viridis", vmin=lo, vmax=hi if hi > lo else lo + 1e-9, aspect="auto"
        )
        for i in range(len(rows)):
            for j in range(len(cols)):
                mean, a, b = m[i, j]
                if not np.isfinite(mean):
                    continue
                half = "" if not np.isfinite(b) else f"\n± {0.5 * (b - a):.2g}"
                ax.text(
                    j,
                    i,
                    f"{mean:.3g}{half}",
                    ha="center",
                    va="center",
                    fontsize=7,
                    color="w" if mean < 0.5 * (lo + hi) else "k",
                )
        if not np.isfinite(m[..., 0]).any():
            ax.text(0.5, 0.5, "no trial to average", ha="center", transform=ax.transAxes)
        ax.set_xticks(range(len(cols)), [_text(v) for v in cols])
        ax.set_yticks(range(len(rows)), [_text(v) for v in rows])
        ax.set_xlabel(grid[1].key)
        ax.set_ylabel(grid[0].key)
        ax.set_title(name, fontsize=9)
    fig.colorbar(im, ax=axes[0].tolist(), shrink=0.8, label=ylabel)
    fig.suptitle(f"{ylabel}: mean ± 95 % CI half-width over participants and seeds", fontsize=9)
    return fig
