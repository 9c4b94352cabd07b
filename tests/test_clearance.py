"""Swept gaps between segments and obstacles (agents.icmpc.clearance) against brute force."""

from __future__ import annotations

import math

import numpy as np
import pytest

from agents.icmpc.clearance import (
    Shape,
    point_quad_distance,
    quad_gap,
    scene_shapes,
    segment_gap,
)
from scenes.loader import load_scene, parse_scene

LAB = load_scene("lab")
OBSTACLES = [
    {"kind": "box", "centre": [0.5, 0.0], "size": [0.15, 0.15]},
    {"kind": "box", "centre": [0.3, -0.2], "size": [0.4, 0.1], "angle": 0.6},
    {"kind": "circle", "centre": [0.2, 0.1], "radius": 0.25},
    {"kind": "polygon", "vertices": [[0.0, 0.0], [0.6, 0.0], [0.7, 0.3], [0.3, 0.5], [-0.1, 0.3]]},
]


def shape_of(obstacle: dict) -> tuple[Shape, object]:
    scene = parse_scene(
        {
            "workspace": {"x": [-3, 3], "y": [-3, 3]},
            "goal": {"xy": [2.0, 2.0]},
            "obstacles": [obstacle],
            "starts": {"s": {"robot": [-2.0, 2.0, 0.0], "wrist_yaw": 0.0}},
        },
        "<test>",
        "test",
    )
    return scene_shapes(scene)[0], scene.obstacles[0]


def brute(a: np.ndarray, b: np.ndarray, obstacle: object, n: int = 801) -> np.ndarray:
    """Distance from segments a-b to the obstacle, sampled at n points along each."""
    t = np.linspace(0.0, 1.0, n)
    pts = a[:, None] + t[None] * (b - a)[:, None]
    return obstacle.distance(np.stack([pts.real, pts.imag], axis=-1)).min(axis=1)  # type: ignore[attr-defined]


@pytest.mark.parametrize("obstacle", OBSTACLES, ids=lambda o: o["kind"])
def test_segment_gap_is_the_distance_to_the_obstacle(obstacle: dict) -> None:
    shape, ob = shape_of(obstacle)
    rng = np.random.default_rng(3)
    a = rng.uniform(-1, 1.6, 4000) + 1j * rng.uniform(-1, 1.2, 4000)
    b = a + rng.uniform(-0.6, 0.6, 4000) + 1j * rng.uniform(-0.6, 0.6, 4000)
    gap, truth = segment_gap(a, b, shape), brute(a, b, ob)
    # sampling overestimates a distance by at most half a sample's spacing
    assert np.all(gap <= truth + 1e-9) and np.all(truth - gap < 1e-3), np.abs(gap - truth).max()
    assert (gap == 0.0).sum() > 50  # the draw crosses the obstacle often
    cut = segment_gap(a, b, shape, cutoff=0.2)
    near = gap < 0.2
    np.testing.assert_array_equal(cut[near], gap[near])
    assert np.all(cut[~near] >= 0.2 - 1e-12)  # beyond the cutoff: a bound beyond it


def test_a_wall_is_a_segment_with_a_thickness() -> None:
    scene = parse_scene(
        {
            "workspace": {"x": [-3, 3], "y": [-3, 3]},
            "goal": {"xy": [2.0, 2.0]},
            "walls": [{"a": [0.0, 0.0], "b": [1.0, 0.0], "thickness": 0.1}],
            "starts": {"s": {"robot": [-2.0, 2.0, 0.0], "wrist_yaw": 0.0}},
        },
        "<test>",
        "test",
    )
    (wall,) = scene_shapes(scene)
    gap = segment_gap(
        np.array([0.5 + 0.3j, 1.3 + 0.0j, 0.5 - 1j]),
        np.array([0.5 + 0.5j, 1.5 + 0.0j, 0.5 + 1j]),
        wall,
    )
    np.testing.assert_allclose(gap, [0.25, 0.25, 0.0], atol=1e-12)


def test_the_swept_stick_meets_a_box_its_two_positions_miss() -> None:
    (box,) = scene_shapes(LAB)  # 0.15 m box at (0.5, 0)
    # a stick that swings over the box in one step: before and after it is clear of it
    w = np.array([0.5 + 0.6j])
    h0, h1 = np.array([0.0 - 0.2j]), np.array([1.0 - 0.2j])
    assert segment_gap(w, h0, box)[0] > 0.05 and segment_gap(w, h1, box)[0] > 0.05
    assert quad_gap(w, h0, h1, w, box)[0] == 0.0
    # the same swing well above the box stays clear by the gap of its lowest edge
    up = 0.5j
    gap = quad_gap(w + up, h0 + up, h1 + up, w + up, box)[0]
    assert gap == pytest.approx(0.3 - 0.075)


def test_the_goal_inside_the_swept_region() -> None:
    goal = complex(*LAB.goal)
    w0, h0 = np.array([goal + 0.6j - 0.5]), np.array([goal - 0.6j - 0.5])
    w1, h1 = w0 + 1.0, h0 + 1.0  # the stick slides over the goal sideways
    assert point_quad_distance(goal, w0, h0, h1, w1)[0] == 0.0
    assert point_quad_distance(goal, w0, h0, h0, w0)[0] == pytest.approx(0.5)
    assert math.isfinite(point_quad_distance(goal, w0, w0, w0, w0)[0])  # a point sweeps a point
