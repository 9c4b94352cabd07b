"""Plane geometry a simulated person uses to walk round an obstacle on a chosen side.

`Pass` describes one obstacle as a person passes it (its centre, outline, the clearance circle
they keep out of, the obstacle-goal axis and the normal toward their side); `round_point` is
the point to head for next on the shortest way round that circle, as one walks round a
pillar. Map frame, metres; plain floats (one call per tick).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from agents.geometry import segment_distance

if TYPE_CHECKING:
    from scenes.model import Obstacle

__all__ = ["BOUND_SLACK", "Pass", "obstacle_extent", "round_point", "segment_distance", "unit"]

# m: a distance bound (the circle that holds an obstacle) settles a comparison without the exact
# distance only when it clears the threshold by this much, far above any rounding of the two, so
# the comparison comes out as the exact distance would have it
BOUND_SLACK = 1e-9


def obstacle_extent(ob: Obstacle) -> float:
    """Radius (m) of the circle about an obstacle's centre that holds it: a circle's radius,
    or the distance to the farthest vertex of its outline."""
    if ob.kind == "circle":
        return ob.radius
    ox, oy = ob.centre
    return max(math.hypot(vx - ox, vy - oy) for vx, vy in ob.outline())


def unit(x: float, y: float) -> tuple[float, float]:
    """(x, y) scaled to length 1, or (0, 0)."""
    n = math.hypot(x, y)
    return (x / n, y / n) if n > 1e-12 else (0.0, 0.0)


@dataclass(frozen=True, slots=True)
class Pass:
    """One obstacle as a person passes it.

    Attributes:
        cx, cy: reference point of the obstacle, m. extent: radius of the circle round it
            that holds it, m. radius: the clearance circle the person keeps out of, m.
        dx, dy: unit axis from the obstacle toward the goal. nx, ny: unit normal toward the
            chosen side. s: +1 for LEFT, -1 for RIGHT.
        outline: polygon vertices (map, CCW), or () for a circle of radius `extent`.
    """

    cx: float
    cy: float
    extent: float
    radius: float
    dx: float
    dy: float
    nx: float
    ny: float
    s: float
    outline: tuple[tuple[float, float], ...] = ()
    # the outline's edges (ax, ay, bx, by, bx - ax, by - ay, squared length), made once
    edges: tuple[tuple[float, ...], ...] = field(default=(), init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        pts = self.outline
        edges = tuple(
            (ax, ay, bx, by, bx - ax, by - ay, (bx - ax) * (bx - ax) + (by - ay) * (by - ay))
            for (ax, ay), (bx, by) in zip(pts, pts[1:] + pts[:1], strict=True)
        )
        object.__setattr__(self, "edges", edges)

    def gap(self, px: float, py: float) -> float:
        """Distance (m) from (px, py) to the obstacle's outline; 0 inside."""
        if not self.outline:
            return max(0.0, math.hypot(px - self.cx, py - self.cy) - self.extent)
        best, inside, hypot = math.inf, False, math.hypot
        for ax, ay, bx, by, dx, dy, den in self.edges:
            # segment_distance(ax, ay, bx, by, px, py), inline: one call per edge and tick
            t = ((px - ax) * dx + (py - ay) * dy) / den if den > 0.0 else 0.0
            t = 0.0 if t < 0.0 else 1.0 if t > 1.0 else t  # clipped to the edge
            d = hypot(ax + t * dx - px, ay + t * dy - py)
            best = d if d < best else best
            if (ay > py) != (by > py) and px < (bx - ax) * (py - ay) / (by - ay) + ax:
                inside = not inside
        return 0.0 if inside else best

    def segment_gap(self, ax: float, ay: float, bx: float, by: float) -> float:
        """Distance (m) from the segment a-b (the stick) to the obstacle's outline; 0 when it
        touches or crosses it."""
        if not self.outline:
            return max(0.0, segment_distance(ax, ay, bx, by, self.cx, self.cy) - self.extent)
        if self.gap(ax, ay) == 0.0:
            return 0.0
        pts = self.outline
        best = math.inf
        for (px, py), (qx, qy) in zip(pts, pts[1:] + pts[:1], strict=True):
            d1 = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
            d2 = (bx - ax) * (qy - ay) - (by - ay) * (qx - ax)
            d3 = (qx - px) * (ay - py) - (qy - py) * (ax - px)
            d4 = (qx - px) * (by - py) - (qy - py) * (bx - px)
            if d1 * d2 < 0.0 and d3 * d4 < 0.0:
                return 0.0
            best = min(
                best,
                segment_distance(ax, ay, bx, by, px, py),
                segment_distance(px, py, qx, qy, ax, ay),
                segment_distance(px, py, qx, qy, bx, by),
            )
        return best

    def along(self, px: float, py: float) -> float:
        """How far (m) (px, py) is past the obstacle toward the goal (< 0: behind it)."""
        return (px - self.cx) * self.dx + (py - self.cy) * self.dy

    def passes_on_side(self, hx: float, hy: float, tx: float, ty: float) -> bool:
        """Whether walking straight from h to t keeps the obstacle on the far side of the
        chosen one (it lies to the walker's right for LEFT, to their left for RIGHT)."""
        return self.s * ((tx - hx) * (self.cy - hy) - (ty - hy) * (self.cx - hx)) < 0.0


def round_point(p: Pass, hx: float, hy: float, tx: float, ty: float) -> tuple[float, float]:
    """Where to head (a point, m) from (hx, hy) to reach (tx, ty) round `p` on its side.

    Straight to the target when that way is clear of the clearance circle and passes on the
    side; otherwise to the tangent point on the side; on or inside the circle, a point 1 m on
    along it, stepping out.
    """
    rx, ry = hx - p.cx, hy - p.cy
    dist = math.hypot(rx, ry)
    R = p.radius
    if dist <= R * (1.0 + 1e-3):
        ux, uy = unit(rx, ry)
        out = 2.0 * (R - dist) / R
        return hx + p.s * uy + out * ux, hy - p.s * ux + out * uy
    # p.passes_on_side(hx, hy, x, y), inline: s * ((x - hx) * oy - (y - hy) * ox) < 0
    s, cx, cy = p.s, p.cx, p.cy
    ox, oy = cx - hx, cy - hy
    if (
        s * ((tx - hx) * oy - (ty - hy) * ox) < 0.0
        and segment_distance(hx, hy, tx, ty, cx, cy) >= R
    ):
        return tx, ty
    a = math.acos(R / dist)
    best = (tx, ty)
    for sgn in (1.0, -1.0):
        c, sn = math.cos(sgn * a), math.sin(sgn * a)
        qx, qy = cx + R * (c * rx - sn * ry) / dist, cy + R * (sn * rx + c * ry) / dist
        if s * ((qx - hx) * oy - (qy - hy) * ox) < 0.0:
            best = (qx, qy)
    return best
