"""What carrying a stick with a robot lets a walking person do, for every simulated person.

The robot's end of the stick (from the Observation and the scene's wrist position), the pace
the stick allows along it and at the wrist's yaw stops, keeping clear of obstacles and of the
workspace edge, and the limit on how fast a walking velocity changes. Map frame, SI units.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

from agents.humans.passing import BOUND_SLACK, Pass, unit
from agents.humans.walking import CommittedConfig
from agents.types import Observation
from scenes.model import PERSON_RADIUS

if TYPE_CHECKING:
    from scenes.model import Scene

__all__ = [
    "WRONG_WAY",
    "YAW_STOP",
    "Wrist",
    "keep_clear",
    "limit_accel",
    "pace",
    "robot_base",
    "robot_end",
    "robot_end_base",
    "wrong_way",
]

YAW_STOP = 0.02  # rad: the wrist counts as at its stop this close to a yaw limit
WRONG_WAY = 0.02  # m/s, sideways speed of the robot's end toward the other side that counts
Wrist = tuple[float, float, float, float]  # the robot's end: x, y (m), vx, vy (m/s), map


def robot_end(obs: Observation, wrist_xy: tuple[float, float]) -> Wrist:
    """The robot's end of the stick: position (m) and velocity (m/s) in the map frame, from
    the base pose and twist and the wrist's position `wrist_xy` in the base frame (m)."""
    x, y, th = obs.tf_map_robot
    c, s = math.cos(th), math.sin(th)
    rx, ry = c * wrist_xy[0] - s * wrist_xy[1], s * wrist_xy[0] + c * wrist_xy[1]
    v, w = obs.v_robot
    return x + rx, y + ry, v * c - w * ry, v * s + w * rx


def robot_end_base(obs: Observation, wrist_xy: tuple[float, float]) -> tuple[Wrist, Wrist]:
    """`robot_end(obs, wrist_xy)` and `robot_base(obs)` at once (one cosine and sine of the
    heading for both): the same numbers."""
    x, y, th = obs.tf_map_robot
    c, s = math.cos(th), math.sin(th)
    rx, ry = c * wrist_xy[0] - s * wrist_xy[1], s * wrist_xy[0] + c * wrist_xy[1]
    v, w = obs.v_robot
    return (x + rx, y + ry, v * c - w * ry, v * s + w * rx), (x, y, v * c, v * s)


def robot_base(obs: Observation) -> Wrist:
    """The robot's base: position (m) and velocity (m/s, along its heading) in the map frame."""
    x, y, th = obs.tf_map_robot
    v = obs.v_robot[0]
    return x, y, v * math.cos(th), v * math.sin(th)


def wrong_way(p: Pass, wvx: float, wvy: float) -> bool:
    """True while the robot's end, at velocity (wvx, wvy) m/s, moves sideways toward the
    other side of `p` than the person's."""
    return wvx * p.nx + wvy * p.ny < -WRONG_WAY


def pace(
    cfg: CommittedConfig,
    obs: Observation,
    scene: Scene,
    wrist: Wrist,
    vx: float,
    vy: float,
    pull: float,
    lead: float | None = None,
) -> tuple[float, float]:
    """What the stick lets a person walk of `(vx, vy)` m/s.

    Along the stick they stay within `lead` (default `cfg.lead_speed`) of the robot's end's
    speed toward it and within `pull` (m/s) of it away from it. At a wrist yaw stop the stick is
    rigid with the base, and a step across it would shove the robot round, so there they keep
    the robot's pace across the stick too (up to `lead`), as one feels the stick go stiff.
    """
    wx, wy, wvx, wvy = wrist
    hx, hy, _ = obs.tf_map_human
    ax, ay = unit(hx - wx, hy - wy)  # along the stick, away from the wrist
    lead = cfg.lead_speed if lead is None else lead
    along = (vx - wvx) * ax + (vy - wvy) * ay
    excess = along - pull if along > pull else along + lead if along < -lead else 0.0
    vx, vy = vx - excess * ax, vy - excess * ay
    lo, hi = scene.wrist_yaw_limits
    yaw = obs.wrist_yaw
    if yaw > hi - YAW_STOP or yaw < lo + YAW_STOP:  # the stick is rigid with the base
        tx, ty = -ay, ax  # a swing this way turns the stick CCW (yaw up)
        length = math.hypot(hx - wx, hy - wy)
        swing = (vx - wvx) * tx + (vy - wvy) * ty - obs.v_robot[1] * length
        if yaw > hi - YAW_STOP and swing > lead:
            vx, vy = vx - (swing - lead) * tx, vy - (swing - lead) * ty
        elif yaw < lo + YAW_STOP and swing < -lead:
            vx, vy = vx - (swing + lead) * tx, vy - (swing + lead) * ty
    return vx, vy


def keep_clear(
    cfg: CommittedConfig,
    passes: Sequence[Pass],
    scene: Scene | None,
    hx: float,
    hy: float,
    vx: float,
    vy: float,
) -> tuple[float, float]:
    """Drop the part of the velocity (m/s) that walks a person at (hx, hy) into an obstacle
    within `cfg.personal_space` of its outline, or further out within `cfg.margin` of the
    workspace edge.

    This comes last: rather than be walked into an obstacle by the stick, the person holds
    their ground and pushes back on it.
    """
    body = scene.person_radius if scene is not None else PERSON_RADIUS
    space = cfg.personal_space
    for p in passes:
        dx, dy = p.cx - hx, p.cy - hy
        dist = math.hypot(dx, dy)
        if dist - p.extent - body >= space + BOUND_SLACK:
            continue  # beyond the circle that holds the obstacle, so beyond its outline too
        if p.gap(hx, hy) - body < space and dist > 1e-9:
            approach = (vx * dx + vy * dy) / dist
            if approach > 0.0:
                vx, vy = vx - approach * dx / dist, vy - approach * dy / dist
    if scene is not None:
        ws, m = scene.workspace, cfg.margin
        if (hx < ws.x_min + m and vx < 0.0) or (hx > ws.x_max - m and vx > 0.0):
            vx = 0.0
        if (hy < ws.y_min + m and vy < 0.0) or (hy > ws.y_max - m and vy > 0.0):
            vy = 0.0
    return vx, vy


def limit_accel(
    cmd: tuple[float, float], target: tuple[float, float], max_accel: float, dt: float
) -> tuple[float, float]:
    """The walking velocity (m/s) one step of `dt` s from `cmd` toward `target`, changed by
    at most `max_accel` m/s² times `dt`."""
    (cx, cy), (tx, ty) = cmd, target
    ex, ey = tx - cx, ty - cy
    step, n = max_accel * dt, math.hypot(ex, ey)
    if n > step:
        ex, ey = ex * step / n, ey * step / n
    return cx + ex, cy + ey
