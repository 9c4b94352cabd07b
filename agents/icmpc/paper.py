"""Strategy inference as the paper states it (the "paper" model, method.md §5), for m obstacles.

Map frame (m, m/s, rad); N rows per call; a `(2,)` point or velocity is one row and broadcasts.
Strategy columns follow `winding.strategies(m)` (LEFT = -1, RIGHT = +1, first obstacle most
significant; m = 1 gives [LEFT, RIGHT]). `w` is the winding number of the object's path so far
around each obstacle, `(N, m)` turns (`winding.WindingTracker` or `winding.cumulative_winding`).

The model, and the choices made where the paper is silent:

1. Prior with path memory, factorised over obstacles: P_i(LEFT) = clip(0.5 - 2 w_i, 0, 1),
   P_i(RIGHT) = clip(0.5 + 2 w_i, 0, 1) (the two sum to 1 for every w), and
   P(W) = prod_i P_i(W_i). w = 0 gives 1/2 per obstacle; |w_i| >= 1/4 makes obstacle i certain.
   The rule assumes w_i = 0 on the ray behind o_i (the paper: "when p_0, o, g are collinear");
   `winding.initial_winding` anchors a path that starts elsewhere (the caller's choice).
2. Passed: obstacle i is passed once |w_i| >= 1/4 (method.md §2), decided per obstacle from the
   path's winding number, so the decision has memory and agrees with the prior being one-hot.
3. Active obstacle: the nearest (Euclidean distance from the object centre to the obstacle
   centre) obstacle not yet passed; ties go to the lower index. Only it shapes the likelihood;
   the other obstacles' sides are not informed by the current action.
4. Likelihood of an action a given strategy W: a von Mises density over the direction of a,
   P(a | W) = exp(kappa a_hat . mu_W) / (2 pi I0(kappa |mu_W|)) per radian, with
   mu_W = R(+pi/3) n(o - p) if W passes the active obstacle on the LEFT and R(-pi/3) n(o - p)
   if on the RIGHT (the paper's exp(a . R(+-pi/3) po)); once every obstacle is passed,
   mu_W = n(g - p) for every W (most likely action: toward the goal; no evidence).
   - po is the unit vector n(o - p): the evidence does not grow with the distance to the
     obstacle (as in the release).
   - a enters through its direction only, with concentration kappa = 1 by default: a unit
     action gives exactly the paper's exponent, and the speed of a walking person (0.1-1 m/s)
     does not rescale the evidence. The normaliser is the same for every W, so it cancels in
     the posterior.
   - Zero action: a planar speed below `min_speed` = 0.1 m/s (the release's "no action"
     threshold) is uninformative, density 1/(2 pi) for every W. Velocities are in the map frame.
   - Human and robot actions use the same model and are independent given W. For a rollout
     the robot's action is the unit heading of the base (it never reverses), as in the release.
5. Posterior P(W | a_h, a_r, w, p) is proportional to P(W) P(a_h | W) P(a_r | W); the belief
   is carried only through w (the path), not as a recursive filter.
6. Entropy in bits, in [0, m]; `mode` ties go to the lower strategy index (LEFT first).
   With the likelihood acting on one obstacle the posterior stays a product over obstacles,
   so the fused `entropy_of_rollout` sums per-obstacle binary entropies (0 for a passed
   obstacle). Along a rollout, w at each state is the trial's w so far plus the rollout's own
   increments (`winding.cumulative_winding(path, obstacles, p_now, w_now)`).

Guards: a zero vector normalises to zero (at the obstacle centre mu = 0 and the density is
uniform; at the goal n(g - p) = 0), all exponents are shifted by their row maximum, and a row of
weights that underflows falls back to the prior. No NaN or inf leaves for finite inputs.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from agents.icmpc._common import (
    TAU,
    FloatArray,
    IntArray,
    binary_entropy_bits,
    entropy_bits,
    mode,
    norm2,
    rot_matrix,
    rows,
    unit,
)
from agents.icmpc.winding import PASSED_AT, RIGHT, strategy_signs

__all__ = [
    "KAPPA",
    "MIN_SPEED",
    "action_likelihood",
    "active_obstacle",
    "entropy_bits",
    "entropy_of_rollout",
    "mode",
    "nominal_directions",
    "posterior",
    "prior",
    "side_prior",
]

KAPPA = 1.0
MIN_SPEED = 0.1  # m/s
_ROT_L = rot_matrix(math.pi / 3.0)
_ROT_R = rot_matrix(-math.pi / 3.0)
_TWO_SIN_60 = 2.0 * math.sin(math.pi / 3.0)  # |mu_L - mu_R| for a unit n(o - p)


def _w_rows(w: ArrayLike, m: int) -> FloatArray:
    return rows(w, m)


def side_prior(w: ArrayLike) -> FloatArray:
    """Per-obstacle `[P_i(LEFT), P_i(RIGHT)]` `(N, m, 2)` from winding numbers w `(N, m)`."""
    ww = np.atleast_2d(np.asarray(w, dtype=np.float64))
    return np.stack([np.clip(0.5 - 2.0 * ww, 0.0, 1.0), np.clip(0.5 + 2.0 * ww, 0.0, 1.0)], -1)


def prior(w: ArrayLike) -> FloatArray:
    """Prior over the 2^m strategies `(N, 2^m)` from winding numbers w `(N, m)` (or `(m,)`)."""
    sp = side_prior(w)
    n, m = sp.shape[:2]
    right = strategy_signs(m) == RIGHT  # (2^m, m)
    picked = np.where(right[None], sp[:, None, :, 1], sp[:, None, :, 0])  # (N, 2^m, m)
    out: FloatArray = picked.prod(axis=-1)
    return out


def active_obstacle(p: ArrayLike, w: ArrayLike, obstacles: ArrayLike) -> IntArray:
    """Index `(N,)` of the nearest obstacle not yet passed (|w_i| < 1/4), -1 if none."""
    o = rows(obstacles, 2)
    d = rows(p, 2)[:, None, :] - o[None]
    with np.errstate(over="ignore"):
        d2 = d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1]
    live = np.abs(_w_rows(w, o.shape[0])) < PASSED_AT
    d2 = np.where(live, d2, np.inf)
    j = np.argmin(d2, axis=-1)
    out: IntArray = np.where(live.any(axis=-1), j, -1)
    return out


def nominal_directions(
    p: ArrayLike, w: ArrayLike, obstacles: ArrayLike, goal: ArrayLike
) -> FloatArray:
    """Most likely action direction mu_W `(N, 2^m, 2)` (unit, or zero where undefined)."""
    o = rows(obstacles, 2)
    m = o.shape[0]
    pp = rows(p, 2)
    ww = _w_rows(w, m)
    n = max(len(pp), len(ww))
    pp = np.broadcast_to(pp, (n, 2))
    j = active_obstacle(pp, np.broadcast_to(ww, (n, m)), o)
    o_hat = unit(o[np.maximum(j, 0)] - pp)  # (N, 2)
    left = o_hat @ _ROT_L.T
    right = o_hat @ _ROT_R.T
    side = strategy_signs(m)[:, np.maximum(j, 0)].T  # (N, 2^m): sign of the active obstacle
    mu = np.where((side == RIGHT)[..., None], right[:, None, :], left[:, None, :])
    g_hat = unit(rows(goal, 2) - pp)
    out: FloatArray = np.where((j < 0)[:, None, None], g_hat[:, None, :], mu)
    return out


def _direction(v: ArrayLike, min_speed: float) -> FloatArray:
    """Unit direction `(N, 2)` of velocities; zero below `min_speed` (no action)."""
    vv = rows(v, 2)
    speed = norm2(vv)
    out: FloatArray = np.where((speed >= min_speed)[:, None], unit(vv), 0.0)
    return out


def _rows_alike(mu: FloatArray, a: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Nominal directions `(N, K, 2)` and observed directions `(N, 2)` broadcast to one N."""
    n = max(len(mu), len(a))
    return np.broadcast_to(mu, (n,) + mu.shape[1:]), np.broadcast_to(a, (n, 2))


def action_likelihood(
    v: ArrayLike,
    p: ArrayLike,
    w: ArrayLike,
    obstacles: ArrayLike,
    goal: ArrayLike,
    kappa: float = KAPPA,
    min_speed: float = MIN_SPEED,
) -> FloatArray:
    """Density (1/rad) of the direction of velocities v `(N, 2)` m/s under each strategy.

    Returns `(N, 2^m)`: exp(kappa a_hat . mu_W) / (2 pi I0(kappa |mu_W|)); 1/(2 pi) when the
    speed is below `min_speed`.
    """
    mu, a = _rows_alike(nominal_directions(p, w, obstacles, goal), _direction(v, min_speed))
    moving = np.any(a != 0.0, axis=-1)
    k_mu = kappa * np.sqrt((mu * mu).sum(axis=-1))
    dens = np.exp(kappa * np.einsum("nkd,nd->nk", mu, a))
    dens = dens / (TAU * np.i0(k_mu))
    out: FloatArray = np.where(moving[:, None], dens, 1.0 / TAU)
    return out


def posterior(
    p: ArrayLike,
    v_human: ArrayLike,
    v_robot: ArrayLike,
    w: ArrayLike,
    obstacles: ArrayLike,
    goal: ArrayLike,
    kappa: float = KAPPA,
    min_speed: float = MIN_SPEED,
) -> FloatArray:
    """Posterior over the 2^m strategies `(N, 2^m)` given both velocities (m/s, map frame)."""
    s = _direction(v_human, min_speed) + _direction(v_robot, min_speed)
    mu, s = _rows_alike(nominal_directions(p, w, obstacles, goal), s)  # (N, K, 2), (N, 2)
    ll = kappa * np.einsum("nkd,nd->nk", mu, s)
    ll -= ll.max(axis=-1, keepdims=True)
    pr = np.broadcast_to(prior(w), ll.shape)
    wgt = pr * np.exp(ll)
    z = wgt.sum(axis=-1, keepdims=True)
    safe = np.where(z > 0.0, z, 1.0)
    out: FloatArray = np.where(z > 0.0, wgt / safe, pr / pr.sum(axis=-1, keepdims=True))
    return out


def entropy_of_rollout(
    obj_xy: ArrayLike,
    robot_heading: ArrayLike,
    v_human: ArrayLike,
    w: ArrayLike,
    obstacles: ArrayLike,
    goal: ArrayLike,
    kappa: float = KAPPA,
    min_speed: float = MIN_SPEED,
    robot_dir: ArrayLike | None = None,
) -> FloatArray:
    """Posterior entropy (bits) at many rollout states, fused; shape `obj_xy.shape[:-1]`.

    Equals `entropy_bits(posterior(obj_xy, v_human, (cos h, sin h), w, obstacles, goal))`.

    Args:
        obj_xy: object centres `(..., 2)`, m.
        robot_heading: base headings `(...)`, rad (robot action = unit heading vector).
        v_human: the human's velocity `(2,)` or `(..., 2)`, m/s, map frame.
        w: winding numbers at each state `(..., m)` (e.g. `winding.cumulative_winding`).
        obstacles: `(m, 2)`; goal: `(2,)`, m (the goal only matters once all are passed,
            where it adds no evidence).
        robot_dir: the unit heading vectors `(..., 2)` when already at hand (skips cos/sin;
            `robot_heading` is then ignored).
    """
    p = np.asarray(obj_xy, dtype=np.float64)
    shape = p.shape[:-1]
    o = rows(obstacles, 2)
    m = o.shape[0]
    pp = p.reshape(-1, 2)
    ww = np.broadcast_to(np.asarray(w, dtype=np.float64), shape + (m,)).reshape(-1, m)
    if m == 1:  # the only obstacle is either active or passed (one-hot prior, H = 0)
        live = np.flatnonzero(np.abs(ww[:, 0]) < PASSED_AT)
        H = np.zeros(pp.shape[0])
    else:
        pl = np.clip(0.5 - 2.0 * ww, 0.0, 1.0)
        pr = np.clip(0.5 + 2.0 * ww, 0.0, 1.0)
        j = active_obstacle(pp, ww, o)
        h_side = binary_entropy_bits(pl / (pl + pr))  # (S, m)
        H = h_side.sum(axis=-1)
        live = np.flatnonzero(j >= 0)
    if live.size == 0:
        return H.reshape(shape)
    every = live.size == pp.shape[0]
    if robot_dir is None:
        th = np.broadcast_to(np.asarray(robot_heading, dtype=np.float64), shape).reshape(-1)
        th = th if every else th[live]
        cx, cy = np.cos(th), np.sin(th)
    else:
        rd = np.broadcast_to(np.asarray(robot_dir, dtype=np.float64), shape + (2,)).reshape(-1, 2)
        rd = rd if every else rd[live]
        cx, cy = rd[:, 0], rd[:, 1]
    vh = np.asarray(v_human, dtype=np.float64)
    if vh.ndim == 1:
        ah = _direction(vh, min_speed)  # (1, 2), shared by every state
    else:
        ah = _direction(np.broadcast_to(vh, shape + (2,)).reshape(-1, 2), min_speed)
        ah = ah if every else ah[live]
    q = pp if every else pp[live]
    if m == 1:
        ox, oy = o[0, 0] - q[:, 0], o[0, 1] - q[:, 1]
        wl = ww[:, 0] if every else ww[live, 0]
        a, b = 0.5 - 2.0 * wl, 0.5 + 2.0 * wl  # |w| < 1/4: no clipping
    else:
        jl = j[live]
        ox, oy = o[jl, 0] - q[:, 0], o[jl, 1] - q[:, 1]
        a, b = pl[live, jl], pr[live, jl]
    with np.errstate(over="ignore"):
        n = np.sqrt(ox * ox + oy * oy)
    n[n == 0.0] = 1.0
    inv = 1.0 / n
    # log-odds LEFT:RIGHT of the evidence: kappa s . (mu_L - mu_R) = kappa 2 sin60 s . J n(o - p)
    d = (cy + ah[:, 1]) * (ox * inv)
    d -= (cx + ah[:, 0]) * (oy * inv)
    d *= kappa * _TWO_SIN_60
    with np.errstate(over="ignore"):
        h_active = binary_entropy_bits(a / (a + b * np.exp(-d)))
    if m == 1 and every:
        return h_active.reshape(shape)
    H[live] += h_active if m == 1 else h_active - h_side[live, jl]
    out: FloatArray = np.maximum(H, 0.0).reshape(shape)
    return out
