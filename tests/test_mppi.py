"""The generic MPPI and the rollout models: convergence, determinism, bounds, update rule."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from agents.icmpc import reference
from agents.icmpc.dynamics import StickRollout, UnicycleRollout, unicycle_arc_step
from agents.icmpc.mppi import Mppi, MppiError

DT = 0.1
TARGET = np.array([1.0, -0.5])


def integrator_step(s: np.ndarray, u: np.ndarray, t: int) -> np.ndarray:
    """2D double integrator: state (x, y, vx, vy), control = acceleration."""
    p, v = s[:, :2], s[:, 2:]
    return np.concatenate([p + v * DT + 0.5 * u * DT * DT, v + u * DT], axis=1)


def integrator_cost(states: np.ndarray, V: np.ndarray) -> np.ndarray:
    d = states[..., :2] - TARGET
    return (d * d).sum(-1) + 0.1 * (states[..., 2:] ** 2).sum(-1)


def make_integrator(seed: int, samples: int = 200) -> Mppi:
    return Mppi(
        [0.5, 0.5],
        samples,
        20,
        np.random.default_rng(seed),
        temperature=0.1,
        u_min=[-1.0, -1.0],
        u_max=[1.0, 1.0],
        dynamics=integrator_step,
        running_cost=integrator_cost,
    )


def drive(mppi: Mppi, steps: int) -> tuple[np.ndarray, list[np.ndarray]]:
    s = np.zeros(4)
    cmds = []
    for _ in range(steps):
        u = mppi.command(s)
        cmds.append(u)
        s = integrator_step(s[None], u[None], 0)[0]
    return s, cmds


def test_double_integrator_reaches_the_target_and_stays() -> None:
    s, cmds = drive(make_integrator(3), 80)
    assert np.linalg.norm(s[:2] - TARGET) < 0.1
    assert np.linalg.norm(s[2:]) < 0.2
    assert all(np.all(np.abs(u) <= 1.0) for u in cmds)


def test_same_seed_same_commands_other_seed_other_commands() -> None:
    _, a = drive(make_integrator(7), 10)
    _, b = drive(make_integrator(7), 10)
    _, c = drive(make_integrator(8), 10)
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    assert not all(np.array_equal(x, y) for x, y in zip(a, c, strict=True))


def test_shift_noise_after_clamp_perturbation_and_update() -> None:
    """One step against the formulas, with a full (non-diagonal) covariance."""
    sigma = np.array([[0.25, 0.1], [0.1, 1.0]])
    seed, K, T, lam = 11, 6, 4, 0.7
    mppi = Mppi(
        sigma,
        K,
        T,
        np.random.default_rng(seed),
        temperature=lam,
        u_min=[0.0, -1.0],
        u_max=[0.3, 1.0],
        rollout=UnicycleRollout(0.25),
        running_cost=lambda s, V: s[..., 0] ** 2,
        terminal_cost=lambda f: f[:, 1],
    )
    rng = np.random.default_rng(seed)
    chol = np.linalg.cholesky(sigma)
    U0 = rng.standard_normal((1, T, 2)) @ chol.T
    assert np.allclose(mppi.U, U0[0])  # the initial plan is one draw from N(0, Sigma)
    U0 = mppi.U.copy()
    s0 = np.array([0.2, 0.1, 0.3])
    u = mppi.command(s0, u_last=[0.12, -0.4])
    step = mppi.last
    assert step is not None
    U = np.vstack([U0[1:], [0.12, -0.4]])
    assert np.array_equal(step.U_prior, U)
    V = np.clip(U + rng.standard_normal((K, T, 2)) @ chol.T, [0.0, -1.0], [0.3, 1.0])
    assert np.allclose(step.V, V, atol=1e-15)
    assert np.allclose(step.eps, V - U, atol=1e-15)  # noise recomputed after clamping
    pert = lam * np.einsum("tm,mn,ktn->k", U, np.linalg.inv(sigma), V - U)
    assert np.allclose(step.perturbation, pert)
    states = UnicycleRollout(0.25)(s0, V)
    S = (states[..., 0] ** 2).sum(1) + states[:, -1, 1] + pert
    assert np.allclose(step.costs, S)
    w = np.exp(-(S - S.min()) / lam)
    w /= w.sum()
    assert np.allclose(step.weights, w)
    assert np.allclose(mppi.U, U + np.einsum("k,ktm->tm", w, V - U))
    assert np.allclose(u, np.clip(mppi.U[0], [0.0, -1.0], [0.3, 1.0]))


def test_discount_weights_the_running_cost_per_step() -> None:
    mppi = Mppi(
        [0.1, 0.1],
        5,
        6,
        np.random.default_rng(0),
        rollout=UnicycleRollout(0.25),
        running_cost=lambda s, V: np.ones(s.shape[:2]),
        discount=0.9,
    )
    mppi.command(np.zeros(3))
    assert mppi.last is not None
    expected = sum(0.9**t for t in range(6)) + mppi.last.perturbation
    assert np.allclose(mppi.last.costs, expected)


def _nan_some(states: np.ndarray, V: np.ndarray) -> np.ndarray:
    c = states[..., 0] ** 2
    c[::2] = np.nan
    return c


def test_non_finite_costs_get_zero_weight() -> None:
    mppi = Mppi(
        [0.25, 1.0],
        10,
        5,
        np.random.default_rng(1),
        u_min=[0, -1],
        u_max=[0.3, 1],
        rollout=UnicycleRollout(0.25),
        running_cost=_nan_some,
    )
    u = mppi.command(np.zeros(3))
    assert np.all(np.isfinite(u))
    assert mppi.last is not None and mppi.last.nonfinite == 5
    assert np.all(mppi.last.weights[::2] == 0.0)
    assert math.isclose(mppi.last.weights.sum(), 1.0)


def test_all_costs_non_finite_raises_and_keeps_the_plan() -> None:
    mppi = Mppi(
        [0.25, 1.0],
        10,
        5,
        np.random.default_rng(1),
        rollout=UnicycleRollout(0.25),
        running_cost=lambda s, V: np.full(s.shape[:2], np.nan),
    )
    before = mppi.U.copy()
    with pytest.raises(MppiError, match="non-finite"):
        mppi.command(np.zeros(3))
    assert np.array_equal(mppi.U, before)
    assert mppi.last is None


def test_bad_arguments_are_refused_with_the_name() -> None:
    rng = np.random.default_rng(0)
    ok = {"rollout": UnicycleRollout(0.25), "running_cost": integrator_cost}
    with pytest.raises(ValueError, match="temperature"):
        Mppi([1.0, 1.0], 5, 5, rng, temperature=0.0, **ok)
    with pytest.raises(ValueError, match="discount"):
        Mppi([1.0, 1.0], 5, 5, rng, discount=1.5, **ok)
    with pytest.raises(ValueError, match="exactly one"):
        Mppi([1.0, 1.0], 5, 5, rng, dynamics=integrator_step, **ok)
    with pytest.raises(ValueError, match="u_min <= u_max"):
        Mppi([1.0, 1.0], 5, 5, rng, u_min=[1, 1], u_max=[0, 0], **ok)


@settings(max_examples=40, deadline=None)
@given(
    x=st.floats(-5, 5),
    y=st.floats(-5, 5),
    th=st.floats(-10, 10),
    v=st.floats(-2, 2),
    w=st.floats(-5, 5),
    seed=st.integers(0, 2**16),
)
def test_commands_and_samples_stay_within_bounds(
    x: float, y: float, th: float, v: float, w: float, seed: int
) -> None:
    lo, hi = np.array([0.0, -1.0]), np.array([0.3, 1.0])
    mppi = Mppi(
        [0.25, 1.0],
        20,
        15,
        np.random.default_rng(seed),
        u_min=lo,
        u_max=hi,
        rollout=UnicycleRollout(0.25),
        running_cost=lambda s, V: s[..., 0] ** 2,
        terminal_cost=lambda f: (f[:, 1] - 3) ** 2,
    )
    for _ in range(3):
        u = mppi.command([x, y, th], u_last=[v, w])  # u_last may lie outside the bounds
        assert np.all(u >= lo) and np.all(u <= hi)
        assert mppi.last is not None
        sampled = mppi.last.V
        assert np.all(sampled >= lo) and np.all(sampled <= hi)


def test_unicycle_rollout_is_the_exact_arc_of_the_release() -> None:
    rng = np.random.default_rng(5)
    K, T = 40, 15
    V = np.stack([rng.uniform(0, 0.3, (K, T)), rng.uniform(-1, 1, (K, T))], -1)
    V[0, :, 1] = 0.0  # straight
    V[1, :, 1] = 1.0  # the bound
    V[2, 4, 1] = 1e-13  # nearly straight
    s0 = np.array([1.0, 1.5, -1.5])
    out = UnicycleRollout(0.25)(s0, V)
    s = np.tile(s0, (K, 1))
    step = np.tile(s0, (K, 1))
    for t in range(T):
        s = reference.unicycle_step(s, V[:, t])
        step = unicycle_arc_step(step, V[:, t], t)
        assert np.allclose(out[:, t, :2], s[:, :2], rtol=0, atol=1e-12)
        assert np.allclose(np.cos(out[:, t, 2]), np.cos(s[:, 2]), rtol=0, atol=1e-12)
        assert np.allclose(out[:, t, 3], np.cos(s[:, 2]), rtol=0, atol=1e-12)
        assert np.allclose(out[:, t, 4], np.sin(s[:, 2]), rtol=0, atol=1e-12)
        assert np.allclose(step, out[:, t], rtol=0, atol=1e-12)


def test_per_step_and_whole_horizon_planners_agree() -> None:
    def planner(**model: object) -> Mppi:
        return Mppi(
            [0.25, 1.0],
            30,
            10,
            np.random.default_rng(4),
            u_min=[0, -1],
            u_max=[0.3, 1],
            running_cost=lambda s, V: (s[..., 0] - 1) ** 2 + s[..., 1] ** 2,
            **model,
        )  # type: ignore[arg-type]

    a = planner(rollout=UnicycleRollout(0.25))
    b = planner(dynamics=lambda s, u, t: unicycle_arc_step(s, u, t, 0.25))
    for _ in range(3):
        assert np.allclose(a.command([0, 0, 0.3]), b.command([0, 0, 0.3]), atol=1e-12)


def test_stick_model_keeps_the_length_and_follows_both_ends() -> None:
    model = StickRollout(0.25)
    L, wrist = 0.9144, np.array([0.0, -0.4])
    s0 = np.array([1.3572, 1.6, -math.pi / 2])
    wrist_map = s0[:2] + np.array([-0.4, 0.0])  # R(-pi/2) (0, -0.4)
    hand = wrist_map + np.array([-L, 0.0])  # the stick along the arm, person at the far end
    model.context(wrist, hand, (0.0, -0.4), L)
    V = np.zeros((2, 8, 2))
    V[1, :, 0] = 0.3  # sample 1 drives forward (-y), sample 0 stands
    out = model(s0, V)
    centre, u = out[..., 5:7], out[..., 7:9]
    assert np.allclose(np.hypot(u[..., 0], u[..., 1]), 1.0)
    base = out[..., :2]
    wrists = base + np.array([-0.4, 0.0])
    assert np.allclose(centre, wrists + 0.5 * L * u)  # the wrist end moves with the base
    t = 0.25 * np.arange(1, 9)
    h_pred = hand + t[:, None] * np.array([0.0, -0.4])
    for k in range(2):  # the person's end lies on the line to their predicted position
        d = h_pred - wrists[k]
        assert np.allclose(u[k], d / np.linalg.norm(d, axis=1, keepdims=True))
    assert np.all(np.diff(centre[0, :, 1]) < 0)  # a walking person pulls the centre along


WAYS = np.array([[1.0, 1.0], [1.0, -1.0]])  # two equally good ends, either side of y = 0


def two_ways(states: np.ndarray, V: np.ndarray, dearer: float = 0.0) -> np.ndarray:
    """A point moved by its one control: the nearer end costs nothing, the y < 0 one `dearer`."""
    p = states[:, -1, :2]
    lower = 4.0 * ((p - WAYS[1]) ** 2).sum(-1) + dearer
    return np.minimum(4.0 * ((p - WAYS[0]) ** 2).sum(-1), lower)


def one_way_planner(seed: int, classes: bool, dearer: float = 0.0, margin: float = 0.0) -> Mppi:
    return Mppi(
        [0.5, 0.5],
        500,
        1,
        np.random.default_rng(seed),
        dynamics=lambda s, u, t: s + u,
        cost=lambda s, V: two_ways(s, V, dearer),
        U_init=np.zeros((1, 2)),
        classes=(lambda s: (s[:, -1, 1] >= 0).astype(np.int64)) if classes else None,
        switch_margin=margin,
    )


def test_classes_make_the_update_go_one_way_not_between_two() -> None:
    for seed in range(10):
        between = one_way_planner(seed, classes=False).command(np.zeros(2))
        assert abs(between[1]) < 0.3  # both ways averaged: straight between the ends
        mppi = one_way_planner(seed, classes=True)
        u = mppi.command(np.zeros(2))
        assert abs(u[1]) > 0.6  # most of the way to one end
        assert mppi.last is not None and mppi.last.chosen == int(u[1] >= 0)
        other = (mppi.last.states[:, -1, 1] >= 0).astype(int) != mppi.last.chosen
        assert np.all(mppi.last.weights[other] == 0.0)


def test_the_kept_class_stays_within_the_switch_margin() -> None:
    # the y < 0 end costs 0.5 more; a planner that went that way keeps it while 0.5 <= margin
    for margin, expected in ((1.0, 0), (0.2, 1)):
        mppi = one_way_planner(3, classes=True, dearer=0.5, margin=margin)
        mppi.kept = 0
        mppi.command(np.zeros(2))
        assert mppi.last is not None and mppi.last.chosen == expected
    with pytest.raises(ValueError, match="switch_margin"):
        one_way_planner(0, classes=True, margin=-1.0)
