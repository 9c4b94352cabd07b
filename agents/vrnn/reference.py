"""The VRNN baseline's pipeline as the authors' release computes it (vrnn.md §2-§7), numpy only.

History of object poses -> 9-dim sim states -> (30, 8) features -> 16 x 120 sampled steps ->
16 candidate paths of 90 waypoints -> rewards -> the best one, mapped back to the map frame ->
the MPPI tracking cost of base rollouts against it. Quirks are kept, not repaired: six encoder
steps on the oldest history rows, positions reflected while angles rotate, the newest
orientation held along the path, reward walls at 600 / 1200 px in the wrong axes (a phantom
wall just past the lab's obstacle), obstacle distances in the reward rounded to float32.

Shapes: B samples (16 in the release), M obstacles, K rollouts, T steps. Sim units are pixels
of the 1200 x 600 px map (`agents.vrnn.sim`), map units metres and radians. `dtype` is the
precision of the network and of every stage after it: float64 by default, float32 (the
release's precision) on request; `history_states` is float32, as released.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, DTypeLike, NDArray

from agents.vrnn.checkpoint import CheckpointError, read_checkpoint
from agents.vrnn.network import Network
from agents.vrnn.sim import (
    BATCH,
    LAB_CORNER,
    PATH_START,
    History,
    candidate_path,
    state_rows,
    to_sim_xy,
    tracking_targets,
)

__all__ = [
    "features",
    "history_states",
    "load_checkpoint",
    "nominal_path",
    "sample",
    "tracking_cost",
    "waypoint_rewards",
    "waypoints",
]

# every state_dict tensor the network reads, with its shape (the data README's table)
STATE_DICT: dict[str, tuple[int, ...]] = {
    "emb_x.0.weight": (64, 8),
    "emb_x.0.bias": (64,),
    "emb_x.2.weight": (64, 64),
    "emb_x.2.bias": (64,),
    "emb_z.0.weight": (64, 6),
    "emb_z.0.bias": (64,),
    "enc.0.weight": (64, 128),
    "enc.0.bias": (64,),
    "enc.2.weight": (64, 64),
    "enc.2.bias": (64,),
    "enc_mean.weight": (6, 64),
    "enc_mean.bias": (6,),
    "enc_std.weight": (6, 64),
    "enc_std.bias": (6,),
    "prior.0.weight": (64, 64),
    "prior.0.bias": (64,),
    "prior.2.weight": (64, 64),
    "prior.2.bias": (64,),
    "prior_mean.weight": (6, 64),
    "prior_mean.bias": (6,),
    "prior_std.weight": (6, 64),
    "prior_std.bias": (6,),
    "dec.0.weight": (64, 128),
    "dec.0.bias": (64,),
    "dec.2.weight": (8, 64),
    "dec.2.bias": (8,),
    "gru.weight_ih_l0": (192, 128),
    "gru.weight_hh_l0": (192, 64),
    "gru.weight_ih_l1": (192, 64),
    "gru.weight_hh_l1": (192, 64),
    "gru.bias_ih_l0": (192,),
    "gru.bias_hh_l0": (192,),
    "gru.bias_ih_l1": (192,),
    "gru.bias_hh_l1": (192,),
}
GOAL_SIGMA, OBSTACLE_SIGMA, WALL_SIGMA = 300.0, 50.0, 50.0  # px, reward widths
WALLS_X, WALLS_Y = (0.0, 600.0), (0.0, 1200.0)  # px: the shipped window, width on x (§6)
STEP_REWARD = -0.1
DISCOUNT = 0.95  # per tracked path point


def load_checkpoint(path: str | Path) -> dict[str, NDArray]:
    """The VRNN's state_dict `{key: float32 array}` from the release's `model.ckpt`.

    Raises:
        CheckpointError: unreadable, not a PyTorch zip checkpoint, a refused pickle, or not
            the VRNN's checkpoint (a tensor missing or of another shape).
    """
    obj: Any = read_checkpoint(path)
    sd = obj.get("state_dict") if isinstance(obj, dict) else None
    if not isinstance(sd, dict):
        raise CheckpointError(f"{path}: expected a Lightning checkpoint with a state_dict")
    out = {}
    for key, shape in STATE_DICT.items():
        value = sd.get(key)
        if not isinstance(value, np.ndarray) or value.shape != shape:
            got = "missing" if value is None else f"shape {getattr(value, 'shape', '?')}"
            raise CheckpointError(
                f"{path}: expected the VRNN checkpoint of the authors' release; state_dict "
                f"{key!r} should have shape {shape}, got {got}"
            )
        if not np.all(np.isfinite(value)):
            raise CheckpointError(f"{path}: state_dict {key!r} holds NaN or inf")
        out[key] = value
    return out


def sample(
    weights: Mapping[str, NDArray] | Network,
    x: ArrayLike,
    eps: ArrayLike,
    dtype: DTypeLike = np.float64,
) -> NDArray:
    """The network's 120 output steps `(B, 120, 8)` for inputs x `(B, 30, 8)` and noise eps
    `(120, B, 6)` (step t uses eps[t]); only x[:, :6] is read (vrnn.md §5). `weights` is a
    state_dict or a `Network` prepared in `dtype` (faster when called again)."""
    if isinstance(weights, Network):
        net = weights if weights.dtype == np.dtype(dtype) else Network(weights.weights, dtype)
    else:
        net = Network(weights, dtype)
    return net.sample(np.asarray(x), np.asarray(eps))


def history_states(
    poses_real: ArrayLike,
    goal: ArrayLike,
    obstacles: ArrayLike,
    corner: tuple[float, float] = LAB_CORNER,
) -> NDArray:
    """The history `(31, 9)` float32 after feeding object poses `(N, 3)` (map frame, oldest
    first, N >= 1) one by one to an empty history; goal `(2,)` and obstacles `(M, 2)` in m.
    `corner` is the map's (x_max, y_max) the sim map hangs from (the lab's by default)."""
    goal_sim = to_sim_xy(goal, corner).astype(np.float32)
    obstacles_sim = to_sim_xy(np.reshape(obstacles, (-1, 2)), corner).astype(np.float32)
    h = History()
    for row in state_rows(poses_real, goal_sim, obstacles_sim, corner):
        h.append(row)
    return h.array()


def features(
    state_history: ArrayLike, obstacles: ArrayLike, dtype: DTypeLike = np.float64
) -> NDArray:
    """The model input `(30, 8)` of a history `(31, 9)`, obstacles `(M, 2)` in sim px.

    Row t: the step xy[t+1] - xy[t] and (cos, sin)[t+1] - (cos, sin)[t], then the goal and
    the obstacle nearest to the frame's origin, both in state t's frame (rotation [[c, -s],
    [s, c]] from its unnormalised cos and sin, translation xy[t]) and divided by 8.
    """
    sh = np.asarray(state_history, dtype=np.float64)
    xy, cs = sh[:, :2], sh[:, 2:4]
    c, s = cs[:-1, 0, None], cs[:-1, 1, None]
    scale = c * c + s * s

    def ego(p: NDArray) -> NDArray:  # points (30, n, 2) in the frames of states 0..29
        v = p - xy[:-1, None, :]
        x_ego = (c * v[..., 0] + s * v[..., 1]) / scale
        y_ego = (c * v[..., 1] - s * v[..., 0]) / scale
        return np.stack([x_ego, y_ego], axis=-1)

    goal = ego(sh[:-1, None, 4:6])[:, 0]
    obs = ego(np.asarray(obstacles, dtype=np.float64).reshape(1, -1, 2))
    nearest = obs[np.arange(len(obs)), np.argmin(np.hypot(obs[..., 0], obs[..., 1]), axis=1)]
    out = np.concatenate([np.diff(xy, axis=0), np.diff(cs, axis=0), goal / 8, nearest / 8], 1)
    return out.astype(dtype)


def waypoints(state_history: ArrayLike, samples: NDArray) -> NDArray:
    """Candidate paths `(B, 90, 4)` (x px, y px, "cos", "sin"): the newest state's first four
    columns plus the running sum of sampled steps 30..119 (the "cos, sin" are not unit)."""
    smp = np.asarray(samples)
    dt = np.result_type(smp.dtype, np.float32)
    base = np.asarray(state_history)[-1, :4].astype(dt)
    out: NDArray = base + np.cumsum(smp[:, PATH_START:, :4].astype(dt), axis=1)
    return out


def waypoint_rewards(waypoints: NDArray, goal_sim: ArrayLike, obstacles_sim: ArrayLike) -> NDArray:
    """Reward of every waypoint `(B, 90)` float64 (vrnn.md §6), for waypoints `(B, 90, >=2)`
    px, goal `(2,)` and obstacles `(M, 2)` px.

    -0.1 + exp(-|p - g|^2 / 2 300^2) - sum_i exp(-|p - o_i|^2 / 2 50^2) - four wall terms
    at x = 0, x = 600, y = 0, y = 1200 px. Terms in the waypoints' precision, obstacle
    distances rounded to float32, the sum in float64.
    """
    p = np.asarray(waypoints)[..., :2]
    dt = p.dtype
    g = np.asarray(goal_sim).astype(dt)
    total = np.full(p.shape[:-1], STEP_REWARD)
    total += np.exp(-((p - g) ** 2).sum(-1) / dt.type(2 * GOAL_SIGMA**2))
    for o in np.asarray(obstacles_sim).reshape(-1, 2).astype(dt):
        d = np.hypot(p[..., 0] - o[0], p[..., 1] - o[1]).astype(np.float32).astype(dt)
        total -= np.exp(-(d**2) / dt.type(2 * OBSTACLE_SIGMA**2))
    for axis, walls in ((0, WALLS_X), (1, WALLS_Y)):
        for w in walls:
            total -= np.exp(-((p[..., axis] - dt.type(w)) ** 2) / dt.type(2 * WALL_SIGMA**2))
    return total


def nominal_path(
    poses_real: ArrayLike,
    eps: ArrayLike,
    weights: Mapping[str, NDArray] | Network,
    goal: ArrayLike,
    obstacles: ArrayLike,
    dtype: DTypeLike = np.float64,
    corner: tuple[float, float] = LAB_CORNER,
) -> NDArray:
    """The nominal object path `(90, 3)` (x m, y m, theta rad; map frame), end to end: object
    poses `(N, 3)` fed to an empty history, noise eps `(120, 16, 6)`, goal `(2,)` and
    obstacles `(M, 2)` in m. The path is the candidate with the largest summed reward (the
    first on ties)."""
    sh = history_states(poses_real, goal, obstacles, corner)
    goal_sim = to_sim_xy(goal, corner).astype(np.float32)
    obstacles_sim = to_sim_xy(np.reshape(obstacles, (-1, 2)), corner).astype(np.float32)
    x = np.broadcast_to(features(sh, obstacles_sim, np.float32), (BATCH, 30, 8))
    wp = waypoints(sh, sample(weights, x, eps, dtype))
    best = int(np.argmax(waypoint_rewards(wp, goal_sim, obstacles_sim).sum(axis=1)))
    return candidate_path(wp[best], float(sh[-1, 8]), corner)


def tracking_cost(s: ArrayLike, prediction: ArrayLike, tf_R_obj: ArrayLike) -> NDArray:
    """MPPI tracking cost `(K,)` of base rollouts s `(K, T, 3)` (or `(1, K, T, 3)`; the pose
    after each step, map frame) against a nominal path `(>= 3T - 2, 3)`, with the object
    centre in the base frame `tf_R_obj` `(3,)`.

    C_k = sum_i 0.95^i |s_k(i)_xy - q_i|, q_i the translation of path[3 i] composed with
    tf_R_obj^-1: where the base would be with the stick at path point 3 i, the grasp as now.
    """
    st = np.asarray(s, dtype=np.float64)
    st = st.reshape((-1,) + st.shape[-2:])
    T = st.shape[1]
    q = tracking_targets(prediction, tf_R_obj, T)
    d = np.hypot(st[..., 0] - q[:, 0], st[..., 1] - q[:, 1])
    out: NDArray = d @ (DISCOUNT ** np.arange(T))
    return out
