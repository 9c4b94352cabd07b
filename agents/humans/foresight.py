"""What a person carrying the stick sees coming: the stick sweeping into an obstacle, and a robot
that will not give way. Every simulated person uses both. Map frame, SI units, plain floats.

Keeping the stick off an obstacle (`guard_stick`). People who carry a long object watch where
it is going: the study's participants kept the stick off the box with a robot whose obstacle
cost is on its base only (Vanilla-MPC succeeded 88.9 % of the time with them), and the paper
notes that "the slow speed of the robot gave users a relatively long time to change course to
avoid a collision". Each tick the person extrapolates the robot's end of the stick at its
current velocity and their own end at a candidate walking velocity, the stick keeping its
length, `look_ahead` s ahead (at `SAMPLES` instants), and measures how close the stick and their
body come to each obstacle. If the walk they intend keeps both `stick_margin` clear they walk
it; otherwise they take, of a few alternatives, the one closest to it that does: slowing to
half, stopping, going with the robot's end (the stick keeps its angle), or swinging their end
round the wrist either way at 0.3 or 0.6 m/s; when none does, the one that keeps the most
room. A person with a short `look_ahead` sees the box late, and their acceleration limit
(`max_accel`) may not let them swing clear in time: that is how they still hit it.

Leaning to the nearer side (`side_lean`). Walking round an obstacle people take the side that
asks the smaller detour of them: a person whose end of the stick starts off the
obstacle-goal axis leans, in log-odds of LEFT, by `side_lean` per metre of that offset (the
side start puts their end 0.46 m to the right; behind and in front of the robot 0.15 m to the
left). It weighs the sides of those who choose one at the start (committed people, a
switcher's first side) and is part of a responsive person's lean.

Changing side when the robot will not give way (`GiveWay`). A person set on passing an
obstacle on one side watches where the robot will pass it: the robot's body cannot go through
it, so they watch its base, its position across the obstacle-goal axis carried on at its
current lateral velocity until it draws level with the obstacle. While the base, within
`GIVE_WAY_RANGE` of the obstacle and coming toward it, is headed past it on the other side (by
more than `GIVE_WAY_SIDE` off the axis) and is not moving over toward their side (at
`GIVING` or more), the person insists (they keep pulling their way, see
`agents.humans.committed`); after `give_way` s of that in all they take the robot's side, once
per obstacle. A robot that reads them (IC-MPC) usually turns their
way first; one that does not (Vanilla-MPC: "a bad teammate that only does what they think is
right", a participant in the paper) is followed.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

from agents.geometry import stick_pose_scalar
from agents.humans.passing import Pass, segment_distance, unit
from agents.humans.walking import CommittedConfig

if TYPE_CHECKING:
    from scenes.model import Scene

__all__ = ["GIVE_WAY_RANGE", "SAMPLES", "GiveWay", "guard_stick", "p_left", "side_lean"]

SAMPLES = 4  # instants of the look-ahead at which the stick is checked
SWINGS = (0.3, -0.3, 0.6, -0.6)  # m/s, swings of their end round the wrist they consider
GIVE_WAY_RANGE = 2.0  # m, along the axis: closer than this a robot's way past counts
GIVE_WAY_SIDE = 0.05  # m, the base headed this far off the axis is taking that side
GIVING = 0.02  # m/s, a base moving over toward the person's side this fast is giving way
MIN_APPROACH = 0.05  # m/s, slower than this toward the obstacle the robot is not coming on
OTHER = {"left": "right", "right": "left"}


def _clearance(
    near: Sequence[Pass],
    wx: float,
    wy: float,
    wvx: float,
    wvy: float,
    hx: float,
    hy: float,
    ux: float,
    uy: float,
    length: float,
    body: float,
    horizon: float,
    margin: float,
) -> float:
    """Least room (m) between the stick or the body (radius `body`) and any obstacle of `near`
    over the next `horizon` s, the robot's end moving at (wvx, wvy) and the person's at
    (ux, uy), the stick keeping its `length`. Room of `margin` or more may be reported as a
    lower bound (the circle holding the obstacle)."""
    best, hypot = math.inf, math.hypot
    for j in range(1, SAMPLES + 1) if near else ():
        tau = horizon * j / SAMPLES
        ax, ay = wx + wvx * tau, wy + wvy * tau
        sx, sy = hx + ux * tau - ax, hy + uy * tau - ay
        n = hypot(sx, sy)  # unit(sx, sy), inline: the stick's direction then
        dx, dy = (sx / n, sy / n) if n > 1e-12 else (0.0, 0.0)
        bx, by = ax + length * dx, ay + length * dy
        sx, sy = bx - ax, by - ay
        den = sx * sx + sy * sy
        for p in near:
            cx, cy = p.cx, p.cy
            # segment_distance(ax, ay, bx, by, cx, cy) - extent, inline: <= the true gap
            t = ((cx - ax) * sx + (cy - ay) * sy) / den if den > 0.0 else 0.0
            t = 0.0 if t < 0.0 else 1.0 if t > 1.0 else t
            d = hypot(ax + t * sx - cx, ay + t * sy - cy) - p.extent
            if d < margin:
                d = p.segment_gap(ax, ay, bx, by)
            e = hypot(bx - cx, by - cy) - p.extent - body
            if e < margin:
                e = p.gap(bx, by) - body
            best = d if d < best else best  # min(best, d, e)
            best = e if e < best else best
    return best


def guard_stick(
    cfg: CommittedConfig,
    passes: Sequence[Pass],
    wrist: tuple[float, float, float, float],
    hx: float,
    hy: float,
    vx: float,
    vy: float,
    body: float,
) -> tuple[float, float, bool]:
    """The walking velocity (m/s) that keeps the stick and the body off the obstacles.

    Args:
        wrist: the robot's end (x, y m, vx, vy m/s). hx, hy: the person's end (their body's
            centre), m. vx, vy: the velocity they intend, m/s. body: their radius, m.
    Returns:
        (vx, vy, changed): the intended velocity when it keeps `cfg.stick_margin` of room over
        `cfg.look_ahead` s, else the closest alternative that does (or that keeps the most
        room); `changed` says whether they departed from their intent.
    """
    T, margin = cfg.look_ahead, cfg.stick_margin
    if T <= 0.0 or not passes:
        return vx, vy, False
    wx, wy, wvx, wvy = wrist
    length = math.hypot(hx - wx, hy - wy)
    if length < 1e-6:
        return vx, vy, False
    # the obstacles the stick could reach in that time (those beyond are skipped)
    reach = T * (math.hypot(wvx, wvy) + max(math.hypot(vx, vy), 0.6)) + margin + body
    near = [p for p in passes if segment_distance(wx, wy, hx, hy, p.cx, p.cy) - p.extent < reach]
    if not near:
        return vx, vy, False
    room = _clearance(near, wx, wy, wvx, wvy, hx, hy, vx, vy, length, body, T, margin)
    if room >= margin:
        return vx, vy, False
    ex, ey = (hx - wx) / length, (hy - wy) / length
    options = [(0.5 * vx, 0.5 * vy), (0.0, 0.0), (wvx, wvy)]
    options += [(wvx - b * ey, wvy + b * ex) for b in SWINGS]
    best, best_room, best_dev = (vx, vy), room, math.inf
    for ux, uy in options:
        r = _clearance(near, wx, wy, wvx, wvy, hx, hy, ux, uy, length, body, T, margin)
        dev = math.hypot(ux - vx, uy - vy)
        if r >= margin and best_room >= margin:
            if dev < best_dev:
                best, best_room, best_dev = (ux, uy), r, dev
        elif r >= margin or r > best_room + 1e-9:
            best, best_room, best_dev = (ux, uy), r, dev
    return best[0], best[1], True


class GiveWay:
    """A person's side, given up for the robot's once the robot will not give way.

    Args:
        patience: `give_way` s of a robot headed past on the other side before they follow it
            (math.inf: never).
    Attributes: `gave_way` (times they took the robot's side), `conflict` (s so far).
    """

    def __init__(self, patience: float) -> None:
        self.patience = patience
        self.gave_way = 0
        self.conflict = 0.0
        self._done: set[int] = set()  # obstacles they already gave way at
        self._t: float | None = None
        self._side = ""  # the side they were set on at the last call

    def reset(self) -> None:
        """Forget the last trial."""
        self.gave_way, self.conflict, self._done, self._t, self._side = 0, 0.0, set(), None, ""

    def side(
        self,
        t: float,
        side: str,
        passes: Sequence[Pass],
        base: tuple[float, float, float, float],
    ) -> str:
        """The side to take at time `t` (s), set on `side`; `passes` are the obstacles (any
        side's normals; only the axes are used), `base` the robot's base (x, y m, vx, vy m/s,
        `agents.humans.carrying.robot_base`)."""
        dt = 0.0 if self._t is None else max(0.0, t - self._t)
        self._t = t
        if side != self._side:  # a new mind: what the robot did so far was against the old one
            self.conflict, self._side = 0.0, side
        if not math.isfinite(self.patience):
            return side
        s = 1.0 if side == "left" else -1.0
        wx, wy, wvx, wvy = base
        for i, p in enumerate(passes):
            behind = -p.along(wx, wy)
            approach = wvx * p.dx + wvy * p.dy
            if behind <= 0.0 or behind > GIVE_WAY_RANGE or i in self._done:
                continue
            left_x, left_y = -p.dy, p.dx  # the LEFT normal of the axis, whatever p's side
            lateral = (wx - p.cx) * left_x + (wy - p.cy) * left_y
            v_lat = wvx * left_x + wvy * left_y
            if approach > MIN_APPROACH:
                lateral += v_lat * min(behind / approach, 3.0)
            if approach > MIN_APPROACH and -s * lateral > GIVE_WAY_SIDE and s * v_lat < GIVING:
                self.conflict += dt
                if self.conflict >= self.patience:
                    self._done.add(i)
                    self.gave_way += 1
                    self.conflict, self._side = 0.0, OTHER[side]
                    return OTHER[side]
            return side  # only the first obstacle still ahead of the robot counts
        return side


def side_lean(scene: Scene, start: str, lean: float) -> float:
    """The log-odds of LEFT (`lean` 1/m times the offset, m) a person leans by at `start`: the
    offset of their end of the stick to the LEFT of the axis from the obstacle nearest the
    stick's centre to the goal; 0 without obstacles."""
    if not scene.obstacles or lean == 0.0:
        return 0.0
    st = scene.start(start)
    x, y, phi = stick_pose_scalar(st.tf_map_robot, scene.wrist_xy, st.wrist_yaw, scene.stick_length)
    half = 0.5 * scene.stick_length
    hx, hy = x + half * math.sin(phi), y - half * math.cos(phi)
    ob = min(scene.obstacles, key=lambda o: math.hypot(o.centre[0] - x, o.centre[1] - y))
    (ox, oy), (gx, gy) = ob.centre, scene.goal
    dx, dy = unit(gx - ox, gy - oy)
    return lean * (-dy * (hx - ox) + dx * (hy - oy))


def p_left(log_odds: float) -> float:
    """P(LEFT) of a lean in log-odds."""
    return 1.0 / (1.0 + math.exp(-max(-700.0, min(700.0, log_odds))))
