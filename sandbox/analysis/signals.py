"""Metric kernels on plain arrays: acceleration, zig-zags, entropy timing, clearance, paths.

These are the pieces `sandbox.analysis.metrics` assembles from a recording. They take numpy arrays
in SI units and the map frame and know nothing about recordings, so they can be tested on
hand-made trajectories with known answers and reused on motion-capture data from real pilots.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from scenes.model import Obstacle

ANALYSIS_HZ = 10.0  # Hz, the rate the released analysis resamples helmet positions to
PHASES = 3  # phase offsets tried when resampling (evenly spread over one 0.1 s period)


def resample_phases(
    t: ArrayLike, xy: ArrayLike, rate_hz: float = ANALYSIS_HZ, phases: int = PHASES
) -> list[np.ndarray]:
    """Positions resampled to `rate_hz` at `phases` offsets spread over one period.

    Offset j starts the grid at t[0] + j / (phases * rate_hz). When the source rate is a
    multiple of `phases * rate_hz` (120 Hz mocap: offsets of 0, 4 and 8 samples; 60 Hz ticks:
    0, 2 and 4) the grid falls on samples and this is plain decimation; otherwise positions are
    interpolated linearly.

    Args:
        t: sample times `(n,)`, s, increasing.
        xy: positions `(n, 2)`, m.
    Returns:
        `phases` arrays `(n_j, 2)`, m.
    """
    t = np.asarray(t, dtype=float)
    p = np.asarray(xy, dtype=float).reshape(-1, 2)
    out = []
    if t.size == 0:
        return [np.zeros((0, 2)) for _ in range(phases)]
    period = 1.0 / rate_hz
    for j in range(phases):
        t0 = t[0] + j * period / phases
        n = int(math.floor((t[-1] - t0) / period + 1e-9)) + 1 if t[-1] >= t0 else 0
        grid = t0 + period * np.arange(n)
        out.append(np.stack([np.interp(grid, t, p[:, 0]), np.interp(grid, t, p[:, 1])], axis=1))
    return out


def mean_acceleration(
    t: ArrayLike,
    xy: ArrayLike,
    *,
    drop_start: float = 1.0,
    drop_end: float = 4.0,
    rate_hz: float = ANALYSIS_HZ,
    phases: int = PHASES,
) -> float:
    """The person's mean acceleration norm as the released analysis computes it (method.md §6).

    Drop the first `drop_start` s and the last `drop_end` s, resample to `rate_hz` at `phases`
    offsets (`resample_phases`), keep the series whose finite-difference speed has the smallest
    peak, finite-difference it twice (step 1/rate_hz) and average the acceleration norms.

    Args:
        t: sample times `(n,)`, s. xy: positions `(n, 2)`, m (helmet or simulated body).
    Returns:
        m/s²; NaN when fewer than three resampled points remain.
    """
    t = np.asarray(t, dtype=float)
    p = np.asarray(xy, dtype=float).reshape(-1, 2)
    if t.size == 0:
        return math.nan
    keep = (t >= t[0] + drop_start - 1e-9) & (t <= t[-1] - drop_end + 1e-9)
    dt = 1.0 / rate_hz
    best: tuple[float, np.ndarray] | None = None
    for series in resample_phases(t[keep], p[keep], rate_hz, phases):
        if len(series) < 3:
            continue
        v = np.diff(series, axis=0) / dt
        peak = float(np.max(np.hypot(v[:, 0], v[:, 1])))
        if best is None or peak < best[0]:
            best = (peak, v)
    if best is None:
        return math.nan
    a = np.diff(best[1], axis=0) / dt
    return float(np.mean(np.hypot(a[:, 0], a[:, 1])))


def zigzag_count(lateral: ArrayLike, hysteresis: float = 0.05) -> int:
    """How many times a lateral position reverses direction, ignoring wiggles below `hysteresis`.

    A reversal counts when the position retreats more than `hysteresis` (m) from the extreme it
    reached while moving the other way; the first established direction is not a reversal. So
    a path that drifts one way and then goes back across has 1 reversal, a clean S has 2, and
    sensor noise smaller than the hysteresis has none.

    Args:
        lateral: positions `(n,)`, m, along the axis across the direction of travel.
    """
    s = np.asarray(lateral, dtype=float).ravel()
    s = s[np.isfinite(s)]
    if s.size == 0:
        return 0
    direction = 0  # +1 moving up, -1 moving down, 0 not yet established
    lo = hi = s[0]  # extremes since the last reversal
    count = 0
    for x in s[1:]:
        if direction >= 0 and x > hi:
            hi = x
        if direction <= 0 and x < lo:
            lo = x
        if direction >= 0 and hi - x > hysteresis:
            count += direction == 1
            direction, lo = -1, x
        elif direction <= 0 and x - lo > hysteresis:
            count += direction == -1
            direction, hi = 1, x
    return int(count)


def time_to_stay_below(t: ArrayLike, values: ArrayLike, threshold: float = 0.1) -> float | None:
    """First time from which `values` stay below `threshold` until the end, or None.

    Args:
        t: times `(n,)`, s. values: `(n,)`, e.g. entropy in bits (NaN counts as not below).
    Returns:
        s (the time of the first sample of the final run below the threshold); None when the
        last value is not below it or there are no samples.
    """
    t = np.asarray(t, dtype=float).ravel()
    v = np.asarray(values, dtype=float).ravel()
    if v.size == 0:
        return None
    below = v < threshold  # NaN compares False
    if not below[-1]:
        return None
    above = np.flatnonzero(~below)
    first = 0 if above.size == 0 else int(above[-1]) + 1
    return float(t[first])


def path_length(xy: ArrayLike) -> float:
    """Length (m) of the polyline `(n, 2)`, NaN rows skipped."""
    p = np.asarray(xy, dtype=float).reshape(-1, 2)
    p = p[np.all(np.isfinite(p), axis=1)]
    if len(p) < 2:
        return 0.0
    d = np.diff(p, axis=0)
    return float(np.sum(np.hypot(d[:, 0], d[:, 1])))


def lateral_axis(obstacle: ArrayLike, goal: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors `(2,)`: along = from the obstacle to the goal, left = R(+90°)·along.

    A positive lateral coordinate (p − o)·left is the LEFT side (method.md §1).
    """
    d = np.asarray(goal, dtype=float) - np.asarray(obstacle, dtype=float)
    n = float(np.hypot(d[0], d[1]))
    along = d / n if n > 0 else np.array([0.0, -1.0])
    return along, np.array([-along[1], along[0]])


def _point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from points `(..., 2)` to segments a-b `(..., 2)` (broadcast)."""
    ab = b - a
    denom = np.sum(ab * ab, axis=-1)
    s = np.clip(np.sum((p - a) * ab, axis=-1) / np.where(denom > 0, denom, 1.0), 0.0, 1.0)
    c = a + s[..., None] * ab
    return np.hypot(p[..., 0] - c[..., 0], p[..., 1] - c[..., 1])


def _cross(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return (a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1]) - (a[..., 1] - o[..., 1]) * (
        b[..., 0] - o[..., 0]
    )


def segment_clearance(a: ArrayLike, b: ArrayLike, obstacle: Obstacle) -> np.ndarray:
    """Exact distance (m) from segments a-b `(n, 2)` each to the obstacle's surface; 0 on contact.

    For a circle: the centre-to-segment distance minus the radius. For a box or polygon: the
    smaller of the endpoint distances (`Obstacle.distance`, 0 inside) and the vertex-to-segment
    distances, and 0 where the segment crosses an edge.
    """
    a = np.asarray(a, dtype=float).reshape(-1, 2)
    b = np.asarray(b, dtype=float).reshape(-1, 2)
    if obstacle.kind == "circle":
        c = np.asarray(obstacle.centre, dtype=float)
        return np.maximum(_point_segment_distance(c, a, b) - obstacle.radius, 0.0)
    verts = np.asarray(obstacle.outline(), dtype=float)  # (v, 2)
    d = np.minimum(obstacle.distance(a), obstacle.distance(b))
    dv = _point_segment_distance(verts[None], a[:, None], b[:, None]).min(axis=1)
    d = np.minimum(d, dv)
    e0, e1 = verts[None], np.roll(verts, -1, axis=0)[None]
    A, B = a[:, None], b[:, None]
    crosses = (np.sign(_cross(A, B, e0)) * np.sign(_cross(A, B, e1)) < 0) & (
        np.sign(_cross(e0, e1, A)) * np.sign(_cross(e0, e1, B)) < 0
    )
    return np.where(crosses.any(axis=1), 0.0, d)


def rectangle_edges(
    pose: ArrayLike, length: float, width: float, offset: tuple[float, float] = (0.0, 0.0)
) -> tuple[np.ndarray, np.ndarray]:
    """The four edges of a rectangle carried by poses `(n, 3)`: starts and ends `(n, 4, 2)`.

    The rectangle is `length` along the pose's x axis and `width` along its y axis (m),
    centred at `offset` in the pose's frame.
    """
    q = np.asarray(pose, dtype=float).reshape(-1, 3)
    hx, hy = 0.5 * length, 0.5 * width
    local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]]) + np.asarray(offset)
    c, s = np.cos(q[:, 2])[:, None], np.sin(q[:, 2])[:, None]
    x = q[:, :1] + c * local[:, 0] - s * local[:, 1]
    y = q[:, 1:2] + s * local[:, 0] + c * local[:, 1]
    corners = np.stack([x, y], axis=-1)
    return corners, np.roll(corners, -1, axis=1)
