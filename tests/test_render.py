"""The renderer: camera conventions, drawing to scale, overlays from synthetic decision info."""

from __future__ import annotations

import dataclasses
import math
import os

os.environ["SDL_VIDEODRIVER"] = "dummy"
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import numpy as np  # noqa: E402
import pygame  # noqa: E402
import pytest  # noqa: E402

from agents.icmpc import reference  # noqa: E402
from agents.types import HumanCommand, Observation, RobotCommand, Tick  # noqa: E402
from sandbox.ui.camera import Camera  # noqa: E402
from sandbox.ui.model_map import sample_field  # noqa: E402
from sandbox.ui.render import (  # noqa: E402
    Overlays,
    View,
    WorldRenderer,
    side_marginals,
)
from sandbox.ui.theme import THEME, Fonts  # noqa: E402
from scenes.loader import load_scene  # noqa: E402


@pytest.fixture(scope="module")
def renderer() -> WorldRenderer:
    pygame.font.init()
    return WorldRenderer(Fonts())


def tick_at(robot: tuple[float, float, float], human: tuple[float, float], info=None) -> Tick:  # type: ignore[no-untyped-def]
    obs = Observation(0.0, robot, (0.0, 0.0), 0.0, (*human, 0.0), (0.0, 0.0))
    return Tick(0, 0.0, obs, RobotCommand(), HumanCommand(), True, info or {}, {})


def test_camera_has_y_up_and_round_trips() -> None:
    cam = Camera.fit((-1.0, 1.0, -2.0, 2.0), (0, 0, 400, 800), margin=0.0)
    assert cam.px(0.0, 1.0)[1] < cam.px(0.0, 0.0)[1]  # larger y is higher on the screen
    assert cam.px(1.0, 0.0)[0] > cam.px(0.0, 0.0)[0]
    for x, y in ((0.3, -1.2), (-0.9, 1.9)):
        assert cam.metres(*cam.px(x, y)) == pytest.approx((x, y))
    assert cam.scale == pytest.approx(200.0)
    z = cam.zoomed(2.0, about=(0.5, 0.5))
    assert z.px(0.5, 0.5) == pytest.approx(cam.px(0.5, 0.5)) and z.scale == 400.0
    pts = np.array([[0.3, -1.2], [1.0, 2.0]])
    assert cam.px_array(pts) == pytest.approx(np.array([cam.px(*p) for p in pts]))


@pytest.mark.parametrize("size", [None, (0.5, 0.4)])
def test_the_robot_is_drawn_to_scale_and_where_it_is(
    renderer: WorldRenderer, size: tuple[float, float] | None
) -> None:
    scene = load_scene("lab")
    if size is not None:  # a scene with another robot: drawn at its own size
        scene = dataclasses.replace(scene, base_size=size)
    surf = pygame.Surface((800, 800))
    cam = renderer.fit(scene, (0, 0, 800, 800))
    # robot far from everything, facing +x; person and stick out of the way toward -y
    renderer.draw(
        surf,
        View(scene, Overlays(False, False, None, False)),
        tick_at((1.2, -1.5, 0.0), (1.2, -2.4)),
    )
    px = pygame.surfarray.array3d(surf).astype(int)
    robot = np.all(px == np.array(THEME.robot), axis=-1)
    ys, xs = np.nonzero(robot.T)  # rows = y, cols = x
    cx, cy = cam.px(1.2, -1.5)
    assert abs(xs.mean() - cx) < 0.05 * cam.scale and abs(ys.mean() - cy) < 0.05 * cam.scale
    # the footprint's extent along the heading (x) and across it (y), to a couple of pixels
    length, width = scene.base_size
    assert xs.max() - xs.min() == pytest.approx(length * cam.scale, abs=3)
    assert ys.max() - ys.min() == pytest.approx(width * cam.scale, abs=3)


def test_side_marginals_for_two_obstacles() -> None:
    # strategies LL, LR, RL, RR (first obstacle most significant)
    p = side_marginals([0.1, 0.2, 0.3, 0.4], 2)
    assert p == pytest.approx([0.7, 0.6])
    assert side_marginals([0.25, 0.75], 1) == pytest.approx([0.75])
    assert side_marginals([0.5], 2) == pytest.approx([0.5, 0.5])  # malformed: uninformative


def test_model_field_is_the_reference_model() -> None:
    scene = load_scene("lab")
    f = sample_field(scene, "reference", 0, cell=0.1)
    gx, gy = np.meshgrid(f.xs, f.ys)
    pts = np.stack([gx.ravel(), gy.ravel()], -1)
    o, g = scene.obstacle_centres()[0], np.asarray(scene.goal)
    assert f.prior.ravel() == pytest.approx(reference.prior(pts, o, g)[:, 0])
    beside_left = np.argmin(np.hypot(gx - 1.2, gy - 0.0))
    assert f.prior.ravel()[beside_left] == pytest.approx(1.0)  # +x of the box: LEFT for sure
    lik = reference.action_likelihood(f.arrow_xy, o, g)[:, 0, :8]
    best = np.argmax(lik, axis=-1) * math.pi / 4
    expect = np.stack([np.cos(best), np.sin(best)], -1)
    moving = np.any(f.arrow_dir != 0, axis=-1)
    assert moving.mean() > 0.9 and f.arrow_dir[moving] == pytest.approx(expect[moving])


def test_paper_model_field_for_two_obstacles() -> None:
    scene = load_scene("two_obstacles")
    n = 2 ** len(scene.obstacles)
    total = sum(sample_field(scene, "paper", k, cell=0.2).prior for k in range(n))
    assert total == pytest.approx(np.ones_like(total))  # a distribution at every point


def test_overlays_survive_missing_and_nonfinite_info(renderer: WorldRenderer) -> None:
    scene = load_scene("lab")
    surf = pygame.Surface((600, 700))
    renderer.fit(scene, (0, 0, 600, 700))
    bad = {
        "posterior": (float("nan"), 0.5),
        "plan_xy": np.full((15, 2), np.nan),
        "rollouts_xy": np.zeros((3, 15)),  # wrong shape
        "rollout_costs": [1.0],
        "v_human": (float("inf"), 0.0),
    }
    for info in ({}, bad):
        renderer.draw(
            surf,
            View(scene, Overlays(True, True, 1, True)),
            tick_at((1.0, 1.6, -1.57), (0.1, 1.6), info),
        )


def test_rollouts_are_drawn_cheapest_in_green(renderer: WorldRenderer) -> None:
    scene = load_scene("lab")
    surf = pygame.Surface((600, 700))
    cam = renderer.fit(scene, (0, 0, 600, 700))
    xs = np.linspace(1.5, 1.5, 15)
    cheap = np.stack([xs, np.linspace(-0.5, -2.0, 15)], -1)
    dear = cheap + np.array([-1.8, 0.0])
    info = {"rollouts_xy": np.stack([cheap, dear]), "rollout_costs": np.array([1.0, 9.0])}
    renderer.draw(
        surf,
        View(scene, Overlays(False, True, None, False)),
        tick_at((1.0, 2.2, 0.0), (0.1, 2.2), info),
    )
    px = pygame.surfarray.array3d(surf).astype(int)
    x, y = (int(v) for v in cam.px(1.5, -1.2))
    col = px[x - 1 : x + 2, y].mean(0)
    assert col[1] > col[0] + 40, "the cheap rollout is not green"
    x, y = (int(v) for v in cam.px(-0.3, -1.2))
    col = px[x - 1 : x + 2, y].min(0)
    assert abs(col[0] - col[1]) < 30 and col[0] < 230, "the dear rollout is not grey"
