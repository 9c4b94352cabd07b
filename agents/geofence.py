"""The geofence's geometry: which points of the team it watches, and whether a command carries
one of them further out of the workspace. `agents.safety.SafetyLayer` uses it.

The watched points are the base centre and both stick ends, each with its own margin. A point
inside by at least its margin is free; one nearer the edge (or past it) may only move inward:
the points are predicted `GEOFENCE_LOOKAHEAD` s ahead under the command along the exact unicycle
arc, with the wrist yaw held. Map frame, SI units.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

from agents.geometry import stick_pose_scalar
from agents.types import Observation, RobotCommand

if TYPE_CHECKING:
    from scenes.model import Scene

__all__ = ["GEOFENCE_LOOKAHEAD", "arc", "fence_points", "free_check", "geofence"]

GEOFENCE_LOOKAHEAD = 0.1  # s, how far ahead the geofence predicts where a command goes
Pose = tuple[float, float, float]


def arc(tf_map_robot: Pose, cmd: RobotCommand, dt: float = GEOFENCE_LOOKAHEAD) -> Pose:
    """The base pose `dt` s ahead under `cmd` (exact unicycle arc; non-finite parts count 0)."""
    x, y, th = tf_map_robot
    v = cmd.v if math.isfinite(cmd.v) else 0.0
    w = cmd.omega if math.isfinite(cmd.omega) else 0.0
    if abs(w) < 1e-9:
        return (x + v * dt * math.cos(th), y + v * dt * math.sin(th), th)
    r = v / w
    th2 = th + w * dt
    return (x + r * (math.sin(th2) - math.sin(th)), y - r * (math.cos(th2) - math.cos(th)), th2)


def fence_points(
    scene: Scene, tf_map_robot: Pose, wrist_yaw: float, base_margin: float, stick_margin: float
) -> tuple[tuple[str, float, float, float], ...]:
    """(name, x m, y m, margin m) of the base centre and both stick ends for a base pose."""
    ox, oy, oth = stick_pose_scalar(tf_map_robot, scene.wrist_xy, wrist_yaw, scene.stick_length)
    half = 0.5 * scene.stick_length
    dx, dy = -half * math.sin(oth), half * math.cos(oth)  # stick axis, wrist end at +
    return (
        ("base", tf_map_robot[0], tf_map_robot[1], base_margin),
        ("stick wrist end", ox + dx, oy + dy, stick_margin),
        ("stick hand end", ox - dx, oy - dy, stick_margin),
    )


def geofence(
    scene: Scene, obs: Observation, cmd: RobotCommand, base_margin: float, stick_margin: float
) -> str | None:
    """Why `cmd` may not be sent (a watched point near or past the edge moving further out),
    or None when it may."""
    ws = scene.workspace
    if _all_free(scene, obs.tf_map_robot, obs.wrist_yaw, base_margin, stick_margin):
        return None

    def depth(x: float, y: float) -> float:
        return min(x - ws.x_min, ws.x_max - x, y - ws.y_min, ws.y_max - y)

    now = fence_points(scene, obs.tf_map_robot, obs.wrist_yaw, base_margin, stick_margin)
    ahead = None
    for k, (what, x, y, m) in enumerate(now):
        inside = depth(x, y)
        if inside >= m:
            continue
        if ahead is None:
            ahead = fence_points(
                scene, arc(obs.tf_map_robot, cmd), obs.wrist_yaw, base_margin, stick_margin
            )
        if depth(ahead[k][1], ahead[k][2]) < inside - 1e-9:
            where = f"{what} at ({x:.2f}, {y:.2f}) m is"
            if inside < 0.0:
                return f"{where} {-inside:.2f} m outside the workspace, moving further out"
            return f"{where} {inside:.2f} m inside the workspace (margin {m:.2f} m), moving out"
    return None


def _all_free(
    scene: Scene, tf_map_robot: Pose, wrist_yaw: float, base_margin: float, stick_margin: float
) -> bool:
    """True when every watched point is inside by more than its margin (+ 1 um, more than any
    rounding between this and `fence_points`): then no command is refused. The common case,
    answered without building the points."""
    return free_check(scene, base_margin, stick_margin)(tf_map_robot, wrist_yaw)


def free_check(
    scene: Scene, base_margin: float, stick_margin: float
) -> Callable[[Pose, float], bool]:
    """`_all_free` for one scene and pair of margins, its constants bound once: a function of
    the base pose `(x m, y m, theta rad)` and the wrist yaw (rad). When it answers True,
    `geofence` returns None for every command."""
    ws = scene.workspace
    x0, x1, y0, y1 = ws.x_min, ws.x_max, ws.y_min, ws.y_max
    m_base = base_margin + 1e-6
    (wx, wy), length, m = scene.wrist_xy, scene.stick_length, stick_margin + 1e-6
    cos, sin = math.cos, math.sin

    def free(tf_map_robot: Pose, wrist_yaw: float) -> bool:
        x, y, th = tf_map_robot
        if not (x - x0 > m_base and x1 - x > m_base and y - y0 > m_base and y1 - y > m_base):
            return False
        c, s = cos(th), sin(th)
        ax, ay = x + c * wx - s * wy, y + s * wx + c * wy  # the wrist end
        phi = th + wrist_yaw
        bx, by = ax + length * sin(phi), ay - length * cos(phi)  # the hand end
        return (
            ax - x0 > m
            and x1 - ax > m
            and ay - y0 > m
            and y1 - ay > m
            and bx - x0 > m
            and x1 - bx > m
            and by - y0 > m
            and y1 - by > m
        )

    return free
