"""The in-world overlays of a frame, drawn from a tick's decision info: the planner's rollouts
(cheapest on top) and chosen plan, a path predictor's candidate and chosen stick paths, the
person's predicted path at the plan's step, and the belief beside each obstacle (a marker per
side sized by its probability, with an arrow toward the goal and the percentage).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
import pygame

from agents.types import Tick
from sandbox.ui import draw
from sandbox.ui.camera import Camera
from sandbox.ui.theme import Fonts, Theme, lerp
from sandbox.ui.view import SIDE_NAMES, side_marginals
from scenes.model import Scene


def draw_planner(
    surf: pygame.Surface,
    cam: Camera,
    theme: Theme,
    tick: Tick,
    info: Mapping[str, Any],
    plan_dt: float,
) -> None:
    """The planner overlay: `draw_prediction`, the rollouts (`rollouts_xy` (K, T, 2) m, the
    cheapest by `rollout_costs` on top), the plan (`plan_xy` (T, 2) m) and the person's
    predicted path at `v_human` m/s, one dot per `plan_dt` s."""
    th = theme
    draw_prediction(surf, cam, th, info)
    ro = _array(info.get("rollouts_xy"), 3)
    if ro is not None and ro.shape[-1] == 2 and len(ro):
        costs = _array(info.get("rollout_costs"), 1)
        order = np.arange(len(ro))
        rank = np.zeros(len(ro))
        if costs is not None and len(costs) == len(ro) and np.all(np.isfinite(costs)):
            order = np.argsort(-costs)  # expensive first, the cheapest drawn on top
            rank[order] = np.linspace(1.0, 0.0, len(ro)) if len(ro) > 1 else 0.0
        px = cam.px_array(ro)
        for k in order:
            if np.all(np.isfinite(px[k])):
                col = lerp((0, 158, 115), (200, 200, 205), float(rank[k]))
                draw.polyline(surf, col, px[k], 1)
    plan = _array(info.get("plan_xy"), 2)
    if plan is not None and plan.shape[-1] == 2 and len(plan) and np.all(np.isfinite(plan)):
        pts = cam.px_array(plan)
        draw.polyline(surf, th.plan, pts, 3)
        for p in pts[::3]:
            draw.disc(surf, th.plan, (p[0], p[1]), 3)
    vh = np.asarray(info.get("v_human", tick.obs.v_map_human), dtype=float).ravel()
    if vh.size < 2 or not np.all(np.isfinite(vh)):
        return
    n = len(plan) if plan is not None and len(plan) else 15
    hx, hy, _ = tick.obs.tf_map_human
    steps = np.arange(n + 1)[:, None] * plan_dt
    pred = np.array([hx, hy]) + steps * vh[None, :2]
    if np.all(np.isfinite(pred)) and math.hypot(vh[0], vh[1]) > 1e-3:
        px = cam.px_array(pred)
        draw.polyline(surf, lerp(th.human_pred, th.floor, 0.5), px, 1)
        for p in px[1:]:  # one dot per plan step: equal time apart
            draw.disc(surf, th.human_pred, (p[0], p[1]), 3)
        draw.ring(surf, th.human_pred, (px[-1][0], px[-1][1]), 6, 2)


def draw_prediction(
    surf: pygame.Surface, cam: Camera, theme: Theme, info: Mapping[str, Any]
) -> None:
    """A path predictor's candidate paths of the stick (pale) and the chosen one (the
    VRNN's `candidates_xy` (N, T, 2) m, `prediction_xy` (T, 2) m), under the robot's
    rollouts and plan."""
    th = theme
    candidates = _array(info.get("candidates_xy"), 3)
    for path in candidates if candidates is not None else ():
        if path.shape[-1] == 2 and len(path) > 1 and np.all(np.isfinite(path)):
            draw.polyline(surf, lerp(th.stick, th.floor, 0.7), cam.px_array(path), 1)
    pred = _array(info.get("prediction_xy"), 2)
    if pred is not None and pred.shape[-1] == 2 and len(pred) > 1 and np.all(np.isfinite(pred)):
        draw.polyline(surf, th.stick_edge, cam.px_array(pred), 3)


def draw_belief(
    surf: pygame.Surface,
    cam: Camera,
    fonts: Fonts,
    theme: Theme,
    scene: Scene,
    info: Mapping[str, Any],
) -> None:
    """The belief beside each obstacle of `scene`: P(LEFT), P(RIGHT) from the `posterior`
    over the 2^m strategies, as markers (radius grows with sqrt(P)) and percentages."""
    th = theme
    post = info.get("posterior")
    m = len(scene.obstacles)
    if post is None or m == 0:
        return
    p_right = side_marginals(post, m)
    goal = np.asarray(scene.goal, float)
    for i, ob in enumerate(scene.obstacles):
        o = np.asarray(ob.centre, float)
        d = goal - o
        n = d / max(float(np.hypot(*d)), 1e-9)
        size = max(0.5 * max(ob.size) if ob.kind != "circle" else ob.radius, 0.08)
        for side, sign, p in ((0, 1.0, 1.0 - p_right[i]), (1, -1.0, p_right[i])):
            normal = np.array([-n[1], n[0]]) * sign  # R(+pi/2) n is the LEFT side
            c = o + normal * (size + 0.22)
            col = th.left if side == 0 else th.right
            r = cam.length(0.05 + 0.11 * math.sqrt(max(p, 0.0)))
            draw.disc(surf, lerp(col, th.floor, 0.55), cam.px(*c), cam.length(0.16))
            draw.disc(surf, col, cam.px(*c), r)
            a = cam.px(*(c - n * 0.12))
            b = cam.px(*(c + n * 0.12))  # toward the goal: LEFT is on its left
            draw.arrow(surf, th.floor if p > 0.6 else col, a, b, 2, 7)
            name = SIDE_NAMES[side] if m == 1 else f"{SIDE_NAMES[side]} {i + 1}"
            text = f"{name} {100 * p:.0f}%"
            label = fonts.render(fonts.small, text, th.text)
            lp = cam.px(*(c + normal * 0.2))  # beside the marker, away from the box
            lw, lh = label.get_width(), label.get_height()
            ox, oy = cam.px(*o)
            x = lp[0] if lp[0] > ox + 1 else lp[0] - lw if lp[0] < ox - 1 else lp[0] - lw / 2
            y = lp[1] - lh / 2 if abs(lp[0] - ox) > 1 else (lp[1] - lh if lp[1] < oy else lp[1])
            surf.blit(label, (x, y))


def _array(value: Any, ndim: int) -> np.ndarray | None:
    """`value` as a float array with `ndim` dimensions, or None."""
    if value is None:
        return None
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return None
    return a if a.ndim == ndim else None
