"""The paper's inference model: winding prior with path memory, continuous action likelihood."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from agents.icmpc import paper
from agents.icmpc import winding as wn

OBSTACLE = np.array([[0.5, 0.0]])
GOAL = np.array([0.5, -2.5])


def unit_heading(th: np.ndarray) -> np.ndarray:
    return np.stack([np.cos(th), np.sin(th)], axis=-1)


def test_prior_formula_and_memory() -> None:
    w = np.array([[0.0], [-0.1], [0.1], [-0.25], [0.25], [-1.3], [0.7]])
    expected_left = [0.5, 0.7, 0.3, 1.0, 0.0, 1.0, 0.0]
    pr = paper.prior(w)
    np.testing.assert_allclose(pr[:, 0], expected_left, atol=1e-15)
    np.testing.assert_allclose(pr.sum(axis=1), 1.0, atol=1e-15)


def test_prior_factorises_over_obstacles() -> None:
    w = np.array([[-0.1, 0.05], [0.3, 0.0]])
    pr = paper.prior(w)
    assert pr.shape == (2, 4)
    left = np.clip(0.5 - 2 * w, 0, 1)
    for k, signs in enumerate(wn.strategies(2)):
        f = [left[:, i] if s == wn.LEFT else 1 - left[:, i] for i, s in enumerate(signs)]
        np.testing.assert_allclose(pr[:, k], f[0] * f[1], atol=1e-15)


def test_active_obstacle_is_the_nearest_not_passed() -> None:
    obstacles = np.array([[0.0, 0.0], [0.0, -2.0]])
    p = np.array([[0.0, 0.5], [0.0, 0.5], [0.0, 0.5]])
    w = np.array([[0.0, 0.0], [-0.3, 0.0], [-0.3, 0.26]])
    assert paper.active_obstacle(p, w, obstacles).tolist() == [0, 1, -1]


def test_most_likely_directions() -> None:
    p = np.array([0.5, 1.0])  # 1 m behind the obstacle: o - p = (0, -1)
    mu = paper.nominal_vectors(p, [0.0], OBSTACLE, GOAL)[0]
    s = math.sin(math.pi / 3)
    np.testing.assert_allclose(mu, [[s, -0.5], [-s, -0.5]], atol=1e-15)  # LEFT to +x
    far = paper.nominal_vectors([0.5, 2.0], [0.0], OBSTACLE, GOAL)[0]
    np.testing.assert_allclose(far, 2.0 * mu, atol=1e-15)  # the raw vector po: 2 m, twice
    after = paper.nominal_directions([1.5, -1.0], [-0.3], OBSTACLE, GOAL)[0]
    to_goal = np.array([-1.0, -1.5]) / math.hypot(1.0, 1.5)
    np.testing.assert_allclose(after, [to_goal, to_goal], atol=1e-15)
    # the likelihood peaks at mu: compare the density over a fine set of directions
    th = np.linspace(-math.pi, math.pi, 3601)
    dens = paper.action_likelihood(unit_heading(th), p, [0.0], OBSTACLE, GOAL)
    best = unit_heading(th[np.argmax(dens, axis=0)])
    np.testing.assert_allclose(best, mu, atol=2e-3)


def test_likelihood_is_a_density_over_direction() -> None:
    th = np.linspace(-math.pi, math.pi, 20001)[:-1]
    for p, w in (([0.5, 1.0], [0.0]), ([0.9, 0.3], [-0.1]), ([1.5, -1.0], [-0.4])):
        for speed in (0.05, 0.7, 30.0):
            dens = paper.action_likelihood(speed * unit_heading(th), p, w, OBSTACLE, GOAL)
            np.testing.assert_allclose(dens.mean(axis=0) * 2 * math.pi, 1.0, atol=1e-9)
    still = paper.action_likelihood([0.0, 0.0], [0.5, 1.0], [0.0], OBSTACLE, GOAL)
    np.testing.assert_allclose(still, 1 / (2 * math.pi))
    centre = paper.action_likelihood([0.3, 0.0], OBSTACLE[0], [0.0], OBSTACLE, GOAL)
    np.testing.assert_allclose(centre, 1 / (2 * math.pi))


def test_evidence_grows_with_speed_and_with_the_distance_to_the_obstacle() -> None:
    def log_odds(p: list[float], v: list[float]) -> float:
        post = paper.posterior(p, v, [0.0, 0.0], [0.0], OBSTACLE, GOAL)[0]
        return math.log(post[0] / post[1])

    # the paper's exponent a . R(+-pi/3) po: log-odds sqrt(3) |a| |po| sin(angle po -> a)
    assert log_odds([0.5, 1.0], [0.4, 0.0]) == pytest.approx(math.sqrt(3) * 0.4 * 1.0)
    assert log_odds([0.5, 1.0], [0.8, 0.0]) == pytest.approx(2 * log_odds([0.5, 1.0], [0.4, 0.0]))
    assert log_odds([0.5, 2.0], [0.4, 0.0]) == pytest.approx(2 * log_odds([0.5, 1.0], [0.4, 0.0]))
    assert log_odds([0.5, 1.0], [0.01, 0.0]) < 0.02  # a person standing still: no evidence


def test_posterior_follows_the_actions_and_the_path() -> None:
    p = np.array([0.5, 1.6])
    toward_left = paper.posterior(p, [0.5, -0.5], [0.3, -0.1], [0.0], OBSTACLE, GOAL)
    toward_right = paper.posterior(p, [-0.5, -0.5], [-0.3, -0.1], [0.0], OBSTACLE, GOAL)
    still = paper.posterior(p, [0.0, 0.0], [0.0, 0.0], [0.0], OBSTACLE, GOAL)
    assert toward_left[0, 0] > 0.9 and toward_right[0, 1] > 0.9
    np.testing.assert_allclose(still, [[0.5, 0.5]])
    after = paper.posterior([0.6, -1.0], [-0.3, -0.3], [-0.3, -0.3], [-0.45], OBSTACLE, GOAL)
    np.testing.assert_allclose(after, [[1.0, 0.0]])  # memory: a passed side stays certain


def test_entropy_falls_along_a_left_pass() -> None:
    t = np.linspace(0, 1, 60)
    path = np.stack([0.5 + 0.7 * np.sin(math.pi * t), 1.0 - 2.5 * t], axis=1)
    w = wn.cumulative_winding(path, OBSTACLE)
    v = np.gradient(path, axis=0) * 60 / 10  # walked in 10 s
    h = paper.entropy_of_rollout(path, v, [0.0, -0.5], w, OBSTACLE, GOAL)
    assert h[0] > 0.3 and np.all(h[w[:, 0] <= -0.25] == 0.0)


def _reflect(xy: np.ndarray, o: np.ndarray, axis: np.ndarray) -> np.ndarray:
    u = axis / np.linalg.norm(axis)
    d = np.asarray(xy, dtype=float) - o
    return o + 2 * (d @ u)[..., None] * u - d


def _reflect_v(v: np.ndarray, axis: np.ndarray) -> np.ndarray:
    u = axis / np.linalg.norm(axis)
    return 2 * (v @ u)[..., None] * u - v


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_mirror_symmetry_one_obstacle(seed: int) -> None:
    rng = np.random.default_rng(seed)
    o, g = rng.uniform(-2, 2, 2), rng.uniform(-2, 2, 2)
    axis = g - o
    n = 300
    p = rng.uniform(-3, 3, (n, 2))
    vh, vr = rng.uniform(-0.6, 0.6, (n, 2)), rng.uniform(-0.6, 0.6, (n, 2))
    w = rng.uniform(-0.4, 0.4, (n, 1))
    post = paper.posterior(p, vh, vr, w, o, g)
    post_m = paper.posterior(
        _reflect(p, o, axis), _reflect_v(vh, axis), _reflect_v(vr, axis), -w, o, g
    )
    np.testing.assert_allclose(post_m, post[:, ::-1], atol=1e-12)
    np.testing.assert_allclose(paper.prior(-w), paper.prior(w)[:, ::-1], atol=1e-15)


def test_mirror_symmetry_two_obstacles() -> None:
    rng = np.random.default_rng(4)
    obstacles, g = np.array([[0.5, 0.0], [-0.5, 1.5]]), np.array([0.5, -2.5])
    o, axis = np.array([0.0, 0.0]), np.array([0.3, 1.0])
    n = 300
    p = rng.uniform(-3, 3, (n, 2))
    vh, vr = rng.uniform(-0.6, 0.6, (n, 2)), rng.uniform(-0.6, 0.6, (n, 2))
    w = rng.uniform(-0.4, 0.4, (n, 2))
    post = paper.posterior(p, vh, vr, w, obstacles, g)
    ref_obstacles, ref_g = _reflect(obstacles, o, axis), _reflect(g, o, axis)
    post_m = paper.posterior(
        _reflect(p, o, axis), _reflect_v(vh, axis), _reflect_v(vr, axis), -w, ref_obstacles, ref_g
    )
    np.testing.assert_allclose(post_m, post[:, ::-1], atol=1e-12)  # index k -> 3 - k


@pytest.mark.parametrize("m", [1, 2, 3])
def test_fused_entropy_agrees_with_the_plain_functions(m: int) -> None:
    rng = np.random.default_rng(10 + m)
    obstacles, g = rng.uniform(-1.5, 1.5, (m, 2)), np.array([0.5, -2.5])
    p = rng.uniform(-2.5, 2.5, (40, 15, 2))
    vr = rng.uniform(-0.3, 0.3, (40, 15, 2))
    w = rng.uniform(-0.4, 0.4, (40, 15, m))
    vh_rows = rng.uniform(-0.5, 0.5, (40, 15, 2))
    for vh in (np.array([0.0, 0.0]), np.array([0.1, -0.4]), vh_rows):
        fused = paper.entropy_of_rollout(p, vr, vh, w, obstacles, g)
        vflat = np.broadcast_to(vh, p.shape).reshape(-1, 2)
        post = paper.posterior(
            p.reshape(-1, 2), vflat, vr.reshape(-1, 2), w.reshape(-1, m), obstacles, g
        )
        assert fused.shape == (40, 15)
        np.testing.assert_allclose(fused.ravel(), paper.entropy_bits(post), atol=1e-12)
        assert np.all(fused <= m + 1e-12)


finite = st.floats(min_value=-1e300, max_value=1e300, allow_nan=False, allow_infinity=False)
special = st.sampled_from([tuple(OBSTACLE[0]), tuple(GOAL), (0.5, 1.0), (0.0, 0.0)])
point = st.one_of(special, st.tuples(finite, finite))
velocity = st.one_of(st.just((0.0, 0.0)), st.tuples(finite, finite))
winding = st.one_of(st.sampled_from([0.0, 0.25, -0.25, 0.5]), finite)


@settings(max_examples=300, deadline=None)
@given(p=point, vh=velocity, vr=velocity, w1=winding, w2=winding)
def test_no_nan_leaves_the_paper_inference(p, vh, vr, w1, w2) -> None:  # type: ignore[no-untyped-def]
    obstacles = np.array([OBSTACLE[0], [0.0, 0.0]])
    for obs, w in ((OBSTACLE, np.array([w1])), (obstacles, np.array([w1, w2]))):
        m = obs.shape[0]
        post = paper.posterior(p, vh, vr, w, obs, GOAL)
        lik = paper.action_likelihood(vh, p, w, obs, GOAL)
        h = paper.entropy_bits(post)
        fused = paper.entropy_of_rollout(np.array(p), np.array(vr), np.array(vh), w, obs, GOAL)
        for a in (post, lik, h, fused, paper.prior(w)):
            assert np.all(np.isfinite(a))
        np.testing.assert_allclose(post.sum(axis=1), 1.0, atol=1e-12)
        assert post.shape == (1, 2**m) and np.all(post >= 0)
        assert 0.0 <= h[0] <= m + 1e-12 and 0.0 <= fused <= m + 1e-12
