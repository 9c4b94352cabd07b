"""The VRNN's world: the sim map in pixels, the map frame in metres, and the 31-state history.

The model was trained in a 2-D simulator whose map is 1200 x 600 px with its origin at a
corner, both axes at 215.83 px/m (1200 / 5.56 = 600 / 2.78). The release ties that map to the
study's lab through its corner (x_max, y_max) = (1.92, 2.71) m (vrnn.md §2):

    real -> sim: xs = (y_max - y) 1200 / 5.56, ys = (x_max - x) 600 / 2.78, ths = wrap(th + pi)
    sim -> real: x = x_max - ys 2.78 / 600,   y = y_max - xs 5.56 / 1200,  th = wrap(ths - pi)

Positions map by a reflection (the axes swapped and negated) while angles map by a rotation
of pi, so (cos ths, sin ths) is not the heading in sim pixels; the model was fed this and the
release keeps it, so this module does too. `wrap` is atan2(sin, cos), into [-pi, pi].
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np
from numpy.typing import ArrayLike, NDArray

from agents.geometry import compose, inverse

__all__ = [
    "BATCH",
    "HISTORY",
    "LAB_CORNER",
    "PATH_START",
    "PATH_STEPS",
    "PATH_STRIDE",
    "SIM_EXTENT",
    "SIM_SIZE",
    "History",
    "candidate_path",
    "state_rows",
    "to_real_xy",
    "to_sim_xy",
    "tracking_targets",
]

LAB_CORNER = (1.92, 2.71)  # m, (x_max, y_max) of the study's lab, the sim map's origin
SIM_SIZE = (1200.0, 600.0)  # px, the sim map along xs and ys
SIM_EXTENT = (5.56, 2.78)  # m of real y and real x that xs and ys span
HISTORY = 31  # states in the history (about 2 s at 15 Hz)
BATCH = 16  # samples per prediction (the model's batch setting)
PATH_START = 30  # first sampled step that becomes a waypoint (tf2sim's H)
PATH_STEPS = 90  # waypoints of the path: sampled steps 30 .. 119
PATH_STRIDE = 3  # path points per MPPI step: the cost tracks points 0, 3, ..., 3 (T - 1)


def _wrap(a: NDArray) -> NDArray:
    out: NDArray = np.arctan2(np.sin(a), np.cos(a))
    return out


def to_sim_xy(xy_real: ArrayLike, corner: tuple[float, float] = LAB_CORNER) -> NDArray:
    """Map points `(..., 2)` m to sim pixels `(..., 2)` (float64)."""
    p = np.asarray(xy_real, dtype=np.float64)
    xs = (corner[1] - p[..., 1]) * SIM_SIZE[0] / SIM_EXTENT[0]
    ys = (corner[0] - p[..., 0]) * SIM_SIZE[1] / SIM_EXTENT[1]
    return np.stack([xs, ys], axis=-1)


def to_real_xy(xy_sim: NDArray, corner: tuple[float, float] = LAB_CORNER) -> NDArray:
    """Sim pixels `(..., 2)` to map points `(..., 2)` m, in the input's float precision."""
    p = np.asarray(xy_sim)
    dt = p.dtype if p.dtype.kind == "f" else np.dtype(np.float64)
    x = corner[0] - p[..., 1] * dt.type(SIM_EXTENT[1] / SIM_SIZE[1])
    y = corner[1] - p[..., 0] * dt.type(SIM_EXTENT[0] / SIM_SIZE[0])
    return np.stack([x, y], axis=-1).astype(dt, copy=False)


def state_rows(
    poses_real: ArrayLike,
    goal_sim: NDArray,
    obstacles_sim: NDArray,
    corner: tuple[float, float] = LAB_CORNER,
) -> NDArray:
    """The 9-dim states `(N, 9)` float32 of object poses `(N, 3)` (x m, y m, theta rad).

    Each row is [xs, ys, cos ths, sin ths, goal_xs, goal_ys, obs_xs, obs_ys, ths] in sim
    units, the obstacle the one of `obstacles_sim` `(M, 2)` px nearest to (xs, ys) (the first
    on ties); `goal_sim` `(2,)` px. Computed in float64 and rounded to float32, as released.
    """
    poses = np.asarray(poses_real, dtype=np.float64).reshape(-1, 3)
    xy = to_sim_xy(poses[:, :2], corner)
    ths = _wrap(poses[:, 2] + math.pi)
    obs = np.asarray(obstacles_sim, dtype=np.float64).reshape(-1, 2)
    dist = np.hypot(*(xy[:, None, :] - obs[None]).transpose(2, 0, 1))
    nearest = obs[np.argmin(dist, axis=1)]
    goal = np.broadcast_to(np.asarray(goal_sim, dtype=np.float64), (len(poses), 2))
    cols = [xy, np.cos(ths)[:, None], np.sin(ths)[:, None], goal, nearest, ths[:, None]]
    return np.concatenate(cols, axis=1).astype(np.float32)


def candidate_path(
    candidate: NDArray, theta_sim: float, corner: tuple[float, float] = LAB_CORNER
) -> NDArray:
    """One candidate `(90, >=2)` px as the path `(90, 3)` in the map (x m, y m, theta rad),
    the heading held at wrap(theta_sim - pi), theta_sim the newest state's (float32) angle;
    the predicted "cos, sin" are ignored. In the candidate's float precision."""
    xy = to_real_xy(candidate[:, :2], corner)
    th = math.atan2(math.sin(theta_sim - math.pi), math.cos(theta_sim - math.pi))
    return np.concatenate([xy, np.full((len(xy), 1), th, dtype=xy.dtype)], axis=1)


def tracking_targets(path: ArrayLike, tf_R_obj: ArrayLike, T: int) -> NDArray:
    """Where the base would be `(T, 2)` m with the stick at path points 0, 3, ..., 3 (T - 1)
    and the grasp as now: the translation of path[3 i] ∘ tf_R_obj^-1; path `(>= 3T - 2, 3)`,
    tf_R_obj `(3,)` the stick centre in the base frame."""
    pts = np.asarray(path, dtype=np.float64)[: PATH_STRIDE * T : PATH_STRIDE]
    if len(pts) != T:
        raise ValueError(
            f"a path of {len(np.asarray(path))} points is too short for T = {T} "
            f"steps (needs {PATH_STRIDE * (T - 1) + 1})"
        )
    out: NDArray = compose(pts, inverse(np.asarray(tf_R_obj, dtype=np.float64)))[:, :2]
    return out


class History:
    """The newest `HISTORY` states, oldest first, padded as the release pads.

    The first state of a trial fills the whole history (a fresh history is stationary: every
    delta is zero); each later one pushes the oldest out.
    """

    def __init__(self) -> None:
        self._rows: deque[NDArray] = deque(maxlen=HISTORY)

    def clear(self) -> None:
        """Forget every state (a new trial)."""
        self._rows.clear()

    def __len__(self) -> int:
        return len(self._rows)

    def append(self, state: NDArray) -> None:
        """Add one 9-dim state `(9,)`."""
        row = np.asarray(state, dtype=np.float32).reshape(9)
        if not self._rows:
            self._rows.extend([row] * HISTORY)
        else:
            self._rows.append(row)

    def array(self) -> NDArray:
        """The history `(31, 9)` float32, oldest first."""
        if not self._rows:
            raise ValueError("the history is empty: append a state first")
        return np.stack(self._rows)
