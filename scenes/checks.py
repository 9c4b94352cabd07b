"""Geometric checks of a parsed scene: the goal, the obstacles and every start must make sense.

A start is checked the way the simulator builds it: the robot base (a circle around its
footprint), the stick from the wrist and the person (a circle at the stick's far end) must lie
inside the workspace, clear of every obstacle and wall, and the stick must not start in the goal.
"""

from __future__ import annotations

import math
from functools import partial
from typing import Any

import numpy as np

from scenes.model import Scene, SceneError, Start
from scenes.toml_table import Problems

STICK_SAMPLE = 0.01  # m, spacing of the points that stand for the stick


def stick_ends(scene: Scene, start: Start) -> tuple[np.ndarray, np.ndarray]:
    """Map positions `(2,)` of the wrist end and the hand end of the stick at `start`, m.

    The geometry of `agents.geometry.stick_pose`: the wrist sits at `scene.wrist_xy` in the
    base frame and the stick leaves it along R(theta + wrist_yaw)·(0, -1).
    """
    x, y, th = start.tf_map_robot
    c, s = math.cos(th), math.sin(th)
    wx, wy = scene.wrist_xy
    wrist = np.array([x + c * wx - s * wy, y + s * wx + c * wy])
    phi = th + start.wrist_yaw
    return wrist, wrist + scene.stick_length * np.array([math.sin(phi), -math.cos(phi)])


def _xy(p: Any) -> str:
    return f"({float(p[0]):.3f}, {float(p[1]):.3f})"


def check_scene(scene: Scene) -> None:
    """Raise `SceneError` for the geometric problems of `scene` (see the module docstring): the
    first of the goal and the obstacles, and the first of each start, all in one error."""
    found = Problems()
    found.attempt(lambda: _check_fixtures(scene), None)
    solids: list[tuple[str, Any]] = [(f"obstacles[{i}]", o) for i, o in enumerate(scene.obstacles)]
    solids += [(f"walls[{i}]", w) for i, w in enumerate(scene.walls)]
    for start in scene.starts:
        found.attempt(partial(_check_start, scene, start, solids), None)
    found.raise_any(SceneError)


def _check_fixtures(scene: Scene) -> None:
    src, ws = scene.source or scene.name, scene.workspace
    if not ws.contains(*scene.goal):
        raise SceneError(src, "goal.xy", "a goal inside the workspace", list(scene.goal))
    for i, ob in enumerate(scene.obstacles):
        if not ws.contains(*ob.centre):
            where = f" (its centre is at {_xy(ob.centre)})"
            raise SceneError(
                src, f"obstacles[{i}]", "an obstacle inside the workspace", None, where
            )
    solids: list[tuple[str, Any]] = [(f"obstacles[{i}]", o) for i, o in enumerate(scene.obstacles)]
    solids += [(f"walls[{i}]", w) for i, w in enumerate(scene.walls)]
    for key, solid in solids:
        gap = float(solid.distance(np.array(scene.goal)))
        if gap < scene.goal_radius:
            what = (
                f"{key} clear of the goal disc (goal.radius {scene.goal_radius:g} m around goal.xy)"
            )
            raise SceneError(src, key, what, None, f"; it comes within {gap:.3g} m of goal.xy")


def _check_start(scene: Scene, start: Start, solids: list[tuple[str, Any]]) -> None:
    src, key = scene.source or scene.name, f"starts.{start.name}"
    lo, hi = scene.wrist_yaw_limits
    if not lo <= start.wrist_yaw <= hi:
        deg = f"{math.degrees(lo):.1f} to {math.degrees(hi):.1f} deg"
        what = f"an angle within robot.wrist_yaw_limits [{lo:.4f}, {hi:.4f}] rad ({deg})"
        raise SceneError(src, f"{key}.wrist_yaw", what, start.wrist_yaw)
    wrist, hand = stick_ends(scene, start)
    robot_radius = 0.5 * math.hypot(*scene.base_size)  # a circle around the base footprint
    n = int(min(1000, math.ceil(scene.stick_length / STICK_SAMPLE))) + 1
    stick = wrist + np.linspace(0.0, 1.0, n)[:, None] * (hand - wrist)
    parts = (
        ("robot base", np.array([start.tf_map_robot[:2]]), robot_radius, f"{key}.robot"),
        ("stick", stick, 0.0, key),
        ("person", hand[None], scene.person_radius, key),
    )
    for what, points, radius, where in parts:
        _inside(scene, what, points, radius if scene.workspace.walls else 0.0, where)
        for name, solid in solids:
            d = solid.distance(points)
            k = int(np.argmin(d))
            if float(d[k]) <= radius:
                at = (
                    f"; its centre {_xy(points[k])} is {float(d[k]):.2f} m from it and it needs "
                    f"{radius:.2f} m"
                    if radius
                    else f"; it crosses it at {_xy(points[k])}"
                )
                raise SceneError(src, where, f"a start where the {what} clears {name}", None, at)
    to_goal = float(np.min(np.hypot(*(stick - np.array(scene.goal)).T)))
    if to_goal <= scene.goal_radius:
        raise SceneError(
            src,
            key,
            "a start whose stick is outside the goal disc",
            None,
            f"; it is {to_goal:.3g} m from goal.xy (goal.radius {scene.goal_radius:g} m), "
            "so the trial would end at once",
        )


def _inside(scene: Scene, what: str, points: np.ndarray, margin: float, where: str) -> None:
    ws = scene.workspace
    ok = (points[:, 0] - margin >= ws.x_min) & (points[:, 0] + margin <= ws.x_max)
    ok &= (points[:, 1] - margin >= ws.y_min) & (points[:, 1] + margin <= ws.y_max)
    if not ok.all():
        fits = f" with stick.length {scene.stick_length:g} m" if what != "robot base" else ""
        at = f" (it reaches {_xy(points[int(np.argmin(ok))])}{fits})"
        src = scene.source or scene.name
        raise SceneError(src, where, f"a start whose {what} lies inside the workspace", None, at)
