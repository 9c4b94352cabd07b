"""Who leads past an obstacle: the committed person's judgements (`agents.humans.committed`).

`follow_way` is whether they let the robot lead past the active obstacle (dropping back round
the wrist, then following) or walk their own route; `clear_ahead` whether the swing round the
wrist that takes them ahead is clear of it; `steer` bends their direction to their side near an
obstacle; `lead_across` leads the stick over to their side while the two are abreast behind it;
`pull_speed` is how much faster than the robot's end they walk along the stick. Map frame, SI;
each takes the walking settings `cfg` and the obstacles as passed on their side (`Pass`).
"""

from __future__ import annotations

import math

from agents.humans.carrying import Wrist, wrong_way
from agents.humans.passing import Pass, segment_distance, unit
from agents.humans.walking import CommittedConfig
from agents.types import Observation

__all__ = [
    "ABREAST",
    "TRAIL_UNTIL",
    "clear_ahead",
    "follow_way",
    "lead_across",
    "pull_speed",
    "steer",
]

ABREAST = math.cos(math.radians(45.0))  # |cos| of stick to axis below which they are abreast
ROBOT_PACE = 0.25  # m/s, the robot's speed a person expects while judging a swing ahead
ARC_SAMPLES = 12  # points checked along a swing ahead
ARC_ROOM = 0.05  # m, room beyond personal_space a swing ahead must leave
TRAIL_UNTIL = -0.7  # m past an obstacle (< 0: before it) where a follower walks their own way


def follow_way(
    cfg: CommittedConfig,
    trail: set[int],
    obs: Observation,
    key: int,
    p: Pass | None,
    wrist: Wrist,
    stick: tuple[float, float],
    hx: float,
    hy: float,
    body_radius: float,
) -> tuple[float, float] | None:
    """The unit direction they want to walk in: None along the route; or, letting the
    robot lead past the active obstacle `p` (`passes[key]`), back round the wrist and
    then (0, 0): follow. `stick`: the unit vector from the robot's end to the person; `trail`:
    the indices of the obstacles they let the robot lead past (updated); `body_radius`: m."""
    if p is None:
        return None
    wx, wy, wvx, wvy = wrist
    if wrong_way(p, wvx, wvy) or (wx - p.cx) * p.nx + (wy - p.cy) * p.ny <= 0.0:
        trail.discard(key)  # the robot is not on their side: no following it
        return None
    ax, ay = stick
    back = -(ax * p.dx + ay * p.dy)  # > 0: the person is behind the robot's end
    along = p.along(hx, hy)
    abreast = abs(back) < ABREAST and along < 0.0
    if key not in trail and abreast and not clear_ahead(cfg, p, obs, wx, wy, hx, hy, body_radius):
        trail.add(key)
    if key not in trail or along > TRAIL_UNTIL:
        return None
    if back < ABREAST:  # drop back round the wrist
        sx, sy = -ay, ax
        return (-sx, -sy) if sx * p.dx + sy * p.dy > 0.0 else (sx, sy)
    return (0.0, 0.0)


def clear_ahead(
    cfg: CommittedConfig,
    p: Pass,
    obs: Observation,
    wx: float,
    wy: float,
    hx: float,
    hy: float,
    body_radius: float,
) -> bool:
    """Whether the swing round the wrist that takes them ahead of the robot keeps their
    body `personal_space` + `ARC_ROOM` clear of `p`, the robot driving on at `ROBOT_PACE`
    meanwhile. `body_radius`: m."""
    rx, ry = hx - wx, hy - wy
    length = math.hypot(rx, ry)
    a0 = math.atan2(ry, rx)
    turn = (math.atan2(p.dy, p.dx) - a0 + math.pi) % (2.0 * math.pi) - math.pi
    th = obs.tf_map_robot[2]
    for k in range(1, ARC_SAMPLES + 1):
        a = a0 + turn * k / ARC_SAMPLES
        t = length * abs(turn) * k / ARC_SAMPLES / cfg.preferred_speed
        px = wx + ROBOT_PACE * t * math.cos(th) + length * math.cos(a)
        py = wy + ROBOT_PACE * t * math.sin(th) + length * math.sin(a)
        if p.gap(px, py) - body_radius < cfg.personal_space + ARC_ROOM:
            return False
    return True


def steer(
    cfg: CommittedConfig,
    passes: list[Pass],
    wrist: Wrist,
    hx: float,
    hy: float,
    ux: float,
    uy: float,
    body_radius: float,
) -> tuple[float, float]:
    """Bend the walking direction `(ux, uy)` to the chosen side while near an obstacle.

    The nearer the stick (or the person's body, `person_radius` around the hand end) comes to
    an obstacle within `stick_clearance`, the more the person turns toward their side of it
    (`passes`). `body_radius`: m.
    """
    clear = cfg.stick_clearance
    if clear <= 0.0 or not passes:
        return ux, uy
    wx, wy, _, _ = wrist
    for p in passes:
        gap = min(
            segment_distance(wx, wy, hx, hy, p.cx, p.cy),
            math.hypot(hx - p.cx, hy - p.cy) - body_radius,
        )
        gap -= p.extent
        if gap < clear:
            w = min(2.0, 1.0 - gap / clear)
            ux, uy = ux + w * p.nx, uy + w * p.ny
    return unit(ux, uy)


def lead_across(
    cfg: CommittedConfig,
    p: Pass | None,
    wrist: Wrist,
    stick: tuple[float, float],
    ux: float,
    uy: float,
) -> tuple[float, float, bool]:
    """Lead the stick over: while the robot's end is behind the active obstacle and not yet
    clear of it on their side, and the stick runs more across the obstacle-goal axis than
    along it, take no step toward the goal: walk across toward the side, pulling the
    robot's end over at up to `insist_speed`. Returns the direction and whether they are
    leading the stick over. `stick`: the unit vector from the robot's end to the person."""
    if p is None:
        return ux, uy, False
    wx, wy, _, _ = wrist
    clear = (wx - p.cx) * p.nx + (wy - p.cy) * p.ny > p.extent + cfg.personal_space
    w_along = p.along(wx, wy)
    ax, ay = stick
    abreast = abs(ax * p.dx + ay * p.dy) < ABREAST  # the stick more across the axis than along
    if clear or w_along > 0.0 or not abreast:
        return ux, uy, False
    fwd = ux * p.dx + uy * p.dy
    if fwd > 0.0:
        ux, uy = ux - fwd * p.dx, uy - fwd * p.dy
    ux, uy = unit(ux + p.nx, uy + p.ny)
    return ux, uy, True


def pull_speed(cfg: CommittedConfig, p: Pass | None, wrist: Wrist, leading: bool) -> float:
    """How much faster than the robot's end (m/s) they walk away from it along the stick:
    `pull_speed` while the robot carries the stick toward the other side of `p`,
    `insist_speed` while they lead it over, otherwise `lead_speed`."""
    lead = cfg.lead_speed
    pull = max(lead, cfg.pull_speed) if p is not None and wrong_way(p, *wrist[2:]) else lead
    return max(pull, cfg.insist_speed) if leading else pull
