"""Study figures as PNG (matplotlib, Agg backend): stick-path density and entropy over time.

* `trajectory_density`: one panel per condition, a 2D histogram of the stick-centre positions
  of every trial in that condition (log colour scale), with the workspace, obstacles and goal
  drawn: the simulated counterpart of the paper's trajectory figure.
* `entropy_over_time`: the mean (± sd band) over trials of the posterior entropy in 0.1 s bins
  over the first 20 s, one line per condition, as the paper's uncertainty figure.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from scenes.model import Scene

BIN_S = 0.1  # s, entropy bin width
HORIZON_S = 20.0  # s, entropy plotted over the first 20 s
CELL_M = 0.04  # m, trajectory histogram cell


def _pyplot():  # type: ignore[no-untyped-def]
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _draw_scene(ax, scene: Scene) -> None:  # type: ignore[no-untyped-def]
    from matplotlib.patches import Circle, Polygon, Rectangle

    ws = scene.workspace
    ax.add_patch(
        Rectangle(
            (ws.x_min, ws.y_min),
            ws.x_max - ws.x_min,
            ws.y_max - ws.y_min,
            fill=False,
            ls="--",
            lw=1,
            ec="0.4",
        )
    )
    for o in scene.obstacles:
        if o.kind == "circle":
            ax.add_patch(Circle(o.centre, o.radius, fc="0.25", ec="k"))
        else:
            ax.add_patch(Polygon(o.outline(), closed=True, fc="0.25", ec="k"))
    ax.add_patch(Circle(scene.goal, scene.goal_radius, fill=False, ec="tab:green", lw=2))
    ax.plot(*scene.goal, marker="*", color="tab:green", ms=10)
    ax.set_xlim(ws.x_min - 0.1, ws.x_max + 0.1)
    ax.set_ylim(ws.y_min - 0.1, ws.y_max + 0.1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")


def trajectory_density(
    scene: Scene, paths: Mapping[str, Sequence[np.ndarray]], out: str | Path
) -> Path:
    """Write the per-condition stick-centre density figure.

    Args:
        scene: the study's scene (workspace, obstacles, goal).
        paths: condition → list of stick-centre paths `(n_i, 2)`, m, map frame.
        out: PNG path.
    """
    plt = _pyplot()
    from matplotlib.colors import LogNorm

    ws = scene.workspace
    xe = np.arange(ws.x_min, ws.x_max + CELL_M, CELL_M)
    ye = np.arange(ws.y_min, ws.y_max + CELL_M, CELL_M)
    names = list(paths)
    fig, axes = plt.subplots(1, len(names), figsize=(3.2 * len(names) + 0.8, 5.6), squeeze=False)
    hists, counts = {}, {}
    for name in names:
        pts = [p for p in paths[name] if len(p)]
        xy = np.concatenate(pts) if pts else np.zeros((0, 2))
        hist, _, _ = np.histogram2d(xy[:, 0], xy[:, 1], bins=(xe, ye))
        hists[name], counts[name] = np.where(hist > 0, hist, np.nan), len(pts)
    # one colour scale for every panel, so that the conditions compare; a condition without a
    # trial (a pilot stopped early) is an empty panel, not an error
    peak = max((float(np.nanmax(h)) for h in hists.values() if np.isfinite(h).any()), default=1.0)
    norm = LogNorm(vmin=1.0, vmax=max(peak, 2.0))
    for ax, name in zip(axes[0], names, strict=True):
        mesh = ax.pcolormesh(xe, ye, hists[name].T, cmap="magma_r", norm=norm, shading="flat")
        _draw_scene(ax, scene)
        ax.set_title(f"{name} ({counts[name]} trials)")
        fig.colorbar(mesh, ax=ax, shrink=0.6, label="samples per cell")
    axes[0][0].set_ylabel("y (m)")
    fig.suptitle("Stick-centre positions over all trials")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return Path(out)


def bin_series(
    t: np.ndarray, values: np.ndarray, bin_s: float = BIN_S, horizon_s: float = HORIZON_S
) -> np.ndarray:
    """Mean of `values` in bins [k·bin_s, (k+1)·bin_s) for t in [0, horizon_s): `(n_bins,)`.

    Bins with no sample (after the trial ended, or between sparse samples) are NaN.
    """
    n_bins = int(round(horizon_s / bin_s))
    t, v = np.asarray(t, float), np.asarray(values, float)
    ok = np.isfinite(v) & (t >= 0) & (t < horizon_s)
    idx = np.minimum((t[ok] / bin_s + 1e-9).astype(int), n_bins - 1)
    sums = np.bincount(idx, weights=v[ok], minlength=n_bins)
    counts = np.bincount(idx, minlength=n_bins)
    with np.errstate(invalid="ignore"):
        return np.where(counts > 0, sums / np.maximum(counts, 1), np.nan)


def entropy_bands(binned: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(mean, sd, n) per bin over trials' binned series `(n_bins,)` (NaN bins skipped)."""
    if not binned:
        return np.zeros(0), np.zeros(0), np.zeros(0, int)
    x = np.stack(binned)
    n = np.sum(np.isfinite(x), axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.nansum(x, axis=0) / np.where(n > 0, n, 1)
        mean = np.where(n > 0, mean, np.nan)
        dev = np.where(np.isfinite(x), x - mean, 0.0)
        sd = np.sqrt(np.sum(dev**2, axis=0) / np.where(n > 1, n - 1, 1))
        sd = np.where(n > 1, sd, np.nan)
    return mean, sd, n


def entropy_over_time(
    binned: Mapping[str, Sequence[np.ndarray]], out: str | Path, bin_s: float = BIN_S
) -> Path:
    """Write the mean ± sd entropy figure; `binned`: condition → per-trial `bin_series`."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.0, 3.8))
    top = 1.0
    for name, series in binned.items():
        mean, sd, n = entropy_bands(series)
        if mean.size == 0 or not np.isfinite(mean).any():
            continue
        t = (np.arange(mean.size) + 0.5) * bin_s
        top = max(top, float(np.ceil(np.nanmax(mean))))  # m obstacles: up to m bits
        (line,) = ax.plot(t, mean, lw=2, label=f"{name} ({len(series)} trials)")
        sd = np.nan_to_num(sd)
        ax.fill_between(
            t,
            np.maximum(mean - sd, 0.0),
            np.minimum(mean + sd, top),
            color=line.get_color(),
            alpha=0.2,
            lw=0,
        )
    ax.axhline(0.1, color="0.5", ls=":", lw=1, label="0.1 bit")
    ax.set_xlim(0, HORIZON_S)
    ax.set_ylim(-0.05, top + 0.05)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("entropy (bit)")
    ax.set_title("Strategy entropy, mean ± sd over trials")
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return Path(out)
