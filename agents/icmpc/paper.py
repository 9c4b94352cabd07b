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
4. Likelihood of an action a given strategy W, as the paper writes it:
   P(a | W) proportional to exp(kappa a . mu_W), with mu_W = R(+pi/3) po if W passes the
   active obstacle on the LEFT and R(-pi/3) po if on the RIGHT, and po = o - p the raw vector
   from the object to the obstacle (m); once every obstacle is passed, mu_W = g - p for every
   W (most likely action: toward the goal; no evidence). kappa = 1 (s/m^2) is the paper's.
   - a is the raw velocity (m/s), not its direction: the paper's exponent is a . R po, so the
     log-odds LEFT:RIGHT of one action is kappa sqrt(3) |a| |po| sin(angle from po to a). The
     evidence grows with the speed of the action and with the distance to the obstacle. A
     standing agent gives none, so there is no "no action" threshold (a finite-difference
     velocity of a person standing still is millimetres per second: no evidence to speak of).
   - The density over the direction of a at its speed is exp(kappa a . mu_W) /
     (2 pi I0(kappa |a| |mu_W|)) per radian (`action_likelihood`); |mu_L| = |mu_R|, so the
     normaliser cancels in the posterior.
   - Human and robot actions use the same model and are independent given W (the paper).
     The robot's action is its velocity: the base's forward speed along its heading
     (v cos theta, v sin theta), from odometry now and from the rollout's speed in a plan,
     so a robot that stands still says nothing. Velocities are in the map frame.
5. Posterior P(W | a_h, a_r, w, p) is proportional to P(W) P(a_h | W) P(a_r | W); the belief
   is carried only through w (the path), not as a recursive filter.
6. Entropy in bits, in [0, m]; `mode` ties go to the lower strategy index (LEFT first).
   With the likelihood acting on one obstacle the posterior stays a product over obstacles,
   so the fused `entropy_of_rollout` sums per-obstacle binary entropies (0 for a passed
   obstacle). Along a rollout, w at each state is the trial's w so far plus the rollout's own
   increments (`winding.cumulative_winding(path, obstacles, p_now, w_now)`).

The paper profile (`icmpc:paper`, `vanilla:paper`; agents.icmpc.costs.PaperCost) decides the
choices around the model so:

* Likelihood: the paper's exp(a . R(+-pi/3) po) with the raw velocity and the raw vector (item
  4), not unit vectors with a concentration; the person's and the robot's actions alike, with no
  "no action" threshold (the paper has none; a slow action is weak evidence by itself).
* The robot's action is its velocity (odometry's speed now, the rollout's speed in a plan), not
  its heading: the paper's u is a velocity. A robot stopped at the edge, pointing round the
  obstacle, used to score its heading as evidence for nothing.
* J_obs on the object (the stick centre), as the paper states; the team's other bodies are the
  carry profile's business.
* Discount and indexing: the paper's sum_{k=0}^{T} gamma^k J_k(p_{t+k}, u_{t+k}): k = 0 is the
  state now with the first action (its entropy depends on that action), the last state gets
  the last action, gamma = 0.95 for IC-MPC and Vanilla-MPC alike (`vanilla:paper` is the
  paper's comparator; `vanilla` is the release's).
* Stop: the paper states no stop rule; the task is over once any point of the object reaches
  the goal (its success criterion), so the robot stops there (any point of the stick within the
  scene's goal radius), not at the release's base or centre radii.
* The workspace: the paper plans in W (p in W, and a trial whose object leaves W fails); its
  rollouts ignored W, so from the side start the best plans led round the box's +x side and out
  of the workspace, the geofence refused them at the edge (safety stops, turns in place at the
  planner's near-zero turn rate) and the robot froze there while every new plan still drove
  out (winding -0.15, entropy 0.2 bit). Rollout states whose base centre or stick ends pass the
  geofence's margins cost `w_bound` per metre per state (100, a constraint, not a trade-off).

Guards: at the obstacle centre mu = 0 and at the goal g - p = 0 (no evidence); all exponents
are shifted by their row maximum, and a row of weights that underflows or overflows falls back
to the prior. No NaN or inf leaves for finite inputs.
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
    "action_likelihood",
    "active_obstacle",
    "entropy_bits",
    "entropy_of_rollout",
    "mode",
    "nominal_directions",
    "nominal_vectors",
    "posterior",
    "prior",
    "side_prior",
]

KAPPA = 1.0  # s/m^2, scale of the exponent a . mu (the paper's: 1)
_ROT_L = rot_matrix(math.pi / 3.0)
_ROT_R = rot_matrix(-math.pi / 3.0)
_TWO_SIN_60 = 2.0 * math.sin(math.pi / 3.0)  # mu_L - mu_R = 2 sin 60 J po, J = R(pi/2)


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
        d2 = np.minimum(d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1], 1e308)  # not inf
    live = np.abs(_w_rows(w, o.shape[0])) < PASSED_AT
    d2 = np.where(live, d2, np.inf)
    j = np.argmin(d2, axis=-1)
    out: IntArray = np.where(live.any(axis=-1), j, -1)
    return out


def nominal_vectors(
    p: ArrayLike, w: ArrayLike, obstacles: ArrayLike, goal: ArrayLike
) -> FloatArray:
    """The paper's mu_W `(N, 2^m, 2)`, m: R(+-pi/3) (o - p) of the active obstacle, raw
    (LEFT +, RIGHT -), or g - p for every W once all obstacles are passed."""
    o = rows(obstacles, 2)
    m = o.shape[0]
    pp = rows(p, 2)
    ww = _w_rows(w, m)
    n = max(len(pp), len(ww))
    pp = np.broadcast_to(pp, (n, 2))
    j = active_obstacle(pp, np.broadcast_to(ww, (n, m)), o)
    po = o[np.maximum(j, 0)] - pp  # (N, 2)
    left = po @ _ROT_L.T
    right = po @ _ROT_R.T
    side = strategy_signs(m)[:, np.maximum(j, 0)].T  # (N, 2^m): sign of the active obstacle
    mu = np.where((side == RIGHT)[..., None], right[:, None, :], left[:, None, :])
    to_goal = rows(goal, 2) - pp
    out: FloatArray = np.where((j < 0)[:, None, None], to_goal[:, None, :], mu)
    return out


def nominal_directions(
    p: ArrayLike, w: ArrayLike, obstacles: ArrayLike, goal: ArrayLike
) -> FloatArray:
    """Most likely action direction n(mu_W) `(N, 2^m, 2)` (unit, or zero where undefined)."""
    return unit(nominal_vectors(p, w, obstacles, goal))


def action_likelihood(
    v: ArrayLike,
    p: ArrayLike,
    w: ArrayLike,
    obstacles: ArrayLike,
    goal: ArrayLike,
    kappa: float = KAPPA,
) -> FloatArray:
    """Density (1/rad) of the direction of velocities v `(N, 2)` m/s, at their speed, under
    each strategy: exp(kappa v . mu_W) / (2 pi I0(kappa |v| |mu_W|)), `(N, 2^m)`; 1/(2 pi)
    for a zero velocity or a zero mu_W."""
    mu = nominal_vectors(p, w, obstacles, goal)
    vv = rows(v, 2)
    n = max(len(mu), len(vv))
    mu, vv = np.broadcast_to(mu, (n,) + mu.shape[1:]), np.broadcast_to(vv, (n, 2))
    with np.errstate(over="ignore", invalid="ignore"):
        x = kappa * np.einsum("nkd,nd->nk", mu, vv)
        r = kappa * norm2(mu) * norm2(vv)[:, None]  # |x| <= r
        # exp(x) / I0(r) = exp(x - r) / i0e(r), i0e(r) = exp(-r) I0(r): no overflow
        dens = np.exp(np.minimum(x - r, 0.0)) / (TAU * _i0e(r))
    out: FloatArray = np.where(np.isfinite(dens), dens, 1.0 / TAU)
    return out


def _i0e(x: FloatArray) -> FloatArray:
    """exp(-x) I0(x) for x >= 0 (numpy has i0 only): i0 below 700, where it is finite, else
    its asymptotic series (relative error below 1e-12 there)."""
    small = np.minimum(x, 700.0)
    series: FloatArray = np.exp(-small) * np.i0(small)
    big = np.maximum(x, 700.0)
    inv = 1.0 / (8.0 * big)
    asym = (1.0 + inv * (1.0 + 4.5 * inv * (1.0 + 25.0 / 3.0 * inv))) / np.sqrt(TAU * big)
    out: FloatArray = np.where(x < 700.0, series, asym)
    return out


def posterior(
    p: ArrayLike,
    v_human: ArrayLike,
    v_robot: ArrayLike,
    w: ArrayLike,
    obstacles: ArrayLike,
    goal: ArrayLike,
    kappa: float = KAPPA,
) -> FloatArray:
    """Posterior over the 2^m strategies `(N, 2^m)` given both velocities (m/s, map frame)."""
    s = rows(v_human, 2) + rows(v_robot, 2)
    mu = nominal_vectors(p, w, obstacles, goal)
    n = max(len(mu), len(s))
    mu, s = np.broadcast_to(mu, (n,) + mu.shape[1:]), np.broadcast_to(s, (n, 2))
    with np.errstate(over="ignore", invalid="ignore"):
        ll = kappa * np.einsum("nkd,nd->nk", mu, s)
        ll -= ll.max(axis=-1, keepdims=True)
        pr = np.broadcast_to(prior(w), ll.shape)
        wgt = pr * np.exp(ll)
        z = wgt.sum(axis=-1, keepdims=True)
    ok = np.isfinite(z) & (z > 0.0)
    safe = np.where(ok, z, 1.0)
    out: FloatArray = np.where(ok, wgt / safe, pr / pr.sum(axis=-1, keepdims=True))
    return out


def entropy_of_rollout(
    obj_xy: ArrayLike,
    v_robot: ArrayLike,
    v_human: ArrayLike,
    w: ArrayLike,
    obstacles: ArrayLike,
    goal: ArrayLike,
    kappa: float = KAPPA,
) -> FloatArray:
    """Posterior entropy (bits) at many rollout states, fused; shape `obj_xy.shape[:-1]`.

    Equals `entropy_bits(posterior(obj_xy, v_human, v_robot, w, obstacles, goal))`.

    Args:
        obj_xy: object centres `(..., 2)`, m.
        v_robot: the robot's velocities `(..., 2)` (or `(2,)`), m/s, map frame.
        v_human: the human's velocity `(2,)` or `(..., 2)`, m/s, map frame.
        w: winding numbers at each state `(..., m)` (e.g. `winding.cumulative_winding`).
        obstacles: `(m, 2)`; goal: `(2,)`, m (the goal only matters once all are passed,
            where it adds no evidence).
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
    s = _rows_at(v_robot, shape, live, every) + _rows_at(v_human, shape, live, every)
    q = pp if every else pp[live]
    if m == 1:
        ox, oy = o[0, 0] - q[:, 0], o[0, 1] - q[:, 1]
        wl = ww[:, 0] if every else ww[live, 0]
        a, b = 0.5 - 2.0 * wl, 0.5 + 2.0 * wl  # |w| < 1/4: no clipping
    else:
        jl = j[live]
        ox, oy = o[jl, 0] - q[:, 0], o[jl, 1] - q[:, 1]
        a, b = pl[live, jl], pr[live, jl]
    # log-odds LEFT:RIGHT of the evidence: kappa s . (mu_L - mu_R) = kappa 2 sin60 s . J po
    with np.errstate(over="ignore", invalid="ignore"):
        d = s[:, 1] * ox
        d -= s[:, 0] * oy
        d *= kappa * _TWO_SIN_60
        d = np.where(np.isnan(d), 0.0, d)
        h_active = binary_entropy_bits(a / (a + b * np.exp(-d)))
    if m == 1 and every:
        return h_active.reshape(shape)
    H[live] += h_active if m == 1 else h_active - h_side[live, jl]
    out: FloatArray = np.maximum(H, 0.0).reshape(shape)
    return out


def _rows_at(v: ArrayLike, shape: tuple[int, ...], live: IntArray, every: bool) -> FloatArray:
    """Velocities `(2,)` or `(..., 2)` as rows `(n_live, 2)` (or `(1, 2)`) at the live states."""
    vv = np.asarray(v, dtype=np.float64)
    if vv.ndim == 1:
        return vv.reshape(1, 2)
    flat = np.broadcast_to(vv, shape + (2,)).reshape(-1, 2)
    return flat if every else flat[live]
