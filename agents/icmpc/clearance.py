"""Gaps between moving segments and the scene's obstacles, vectorised over samples and steps.

The carry profile costs what can hit something: the stick, the base and the person, swept along
each rollout step. This module measures those sweeps against the scene's static shapes:

* `Shape`: an obstacle as a rounded polygon, the set of points within `radius` of the polygon
  `verts` (a box or polygon: its outline, radius 0; a circle: one vertex, its radius; a wall:
  its two end points, half its thickness). `scene_shapes(scene)` builds them for a scene.
* `segment_gap(a, b, shape, cutoff)`: the distance from each segment a-b to the shape (0 when
  they touch or overlap), e.g. the path of the base centre over one step.
* `quad_gap(w0, h0, h1, w1, shape, cutoff)`: the distance from the region a segment sweeps
  when its ends move w0 -> w1 and h0 -> h1 (the quadrilateral w0 h0 h1 w1) to the shape: the
  stick over one step. Zero when the shape lies inside the swept region, which the four edges
  alone would miss.
* `point_quad_distance(p, w0, h0, h1, w1)`: the same for a single point (the goal).

Points are complex numbers (x + iy, m, map frame) of any common shape. Distances beyond `cutoff`
are not computed exactly: where a lower bound (the distance from the shape's centre less its
extent) already passes `cutoff`, that bound is returned, so callers that only cost gaps below
a threshold pay for the few segments near an obstacle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from agents.icmpc.mppi import FloatArray

if TYPE_CHECKING:
    from scenes.model import Scene

__all__ = [
    "Shape",
    "inside_quad",
    "point_quad_distance",
    "point_segment_distance",
    "quad_gap",
    "scene_shapes",
    "segment_gap",
]

ComplexArray = NDArray[np.complex128]


@dataclass(frozen=True)
class Shape:
    """A rounded polygon: the points within `radius` m of the polygon `verts` (CCW or not).

    Attributes:
        verts: vertices, complex `(n,)`, m: n >= 3 a polygon (inside counts), 2 a segment,
            1 a point. radius: m. name: for messages.
        box: for a rectangle, its half-sizes (m) along its own axes, else None (a rectangle's
            gaps are computed in its frame, a faster path).
        centre: a reference point, m. extent: the largest distance from `centre` to any
            point of the shape, m (radius included). axis: unit complex along the box's x axis.
    """

    verts: ComplexArray
    radius: float
    name: str = ""
    box: tuple[float, float] | None = None

    @property
    def centre(self) -> complex:
        return complex(np.mean(self.verts))

    @property
    def extent(self) -> float:
        return float(np.max(np.abs(self.verts - self.centre))) + self.radius

    @property
    def axis(self) -> complex:
        d = complex(self.verts[1] - self.verts[0])
        return d / abs(d)


def scene_shapes(scene: Scene) -> tuple[Shape, ...]:
    """The scene's obstacles and walls as `Shape`s (the workspace boundary is not one)."""
    out = []
    for i, ob in enumerate(scene.obstacles):
        name = f"obstacles[{i}]"
        if ob.kind == "circle":
            out.append(Shape(np.array([complex(*ob.centre)]), float(ob.radius), name))
            continue
        verts = np.array([complex(x, y) for x, y in ob.outline()])
        half = (0.5 * ob.size[0], 0.5 * ob.size[1]) if ob.kind == "box" else None
        out.append(Shape(verts, 0.0, name, half))
    for i, w in enumerate(scene.walls):
        ends = np.array([complex(*w.a), complex(*w.b)])
        out.append(Shape(ends, 0.5 * w.thickness, f"walls[{i}]"))
    return tuple(out)


def _cross(a: ComplexArray | complex, b: ComplexArray | complex) -> FloatArray:
    """z-component of a x b for planar vectors as complex numbers."""
    out: FloatArray = (np.conj(a) * b).imag
    return out


def point_segment_distance(
    p: ComplexArray | complex, a: ComplexArray | complex, b: ComplexArray | complex
) -> FloatArray:
    """Distance (m) from points p to segments a-b (broadcast), all complex."""
    ab = b - a
    den = (ab * np.conj(ab)).real
    t = ((p - a) * np.conj(ab)).real / np.where(den > 0.0, den, 1.0)
    t = np.minimum(np.maximum(t, 0.0), 1.0)  # np.clip costs more per call
    out: FloatArray = np.abs(a + t * ab - p)
    return out


def _inside(p: ComplexArray, verts: ComplexArray) -> NDArray[np.bool_]:
    """Whether points p lie inside the polygon `verts` (even-odd rule)."""
    inside = np.zeros(p.shape, dtype=bool)
    for v0, v1 in zip(verts, np.roll(verts, -1), strict=True):
        dy = v1.imag - v0.imag
        if dy == 0.0:  # a level edge never straddles a point's level
            continue
        straddle = (v0.imag > p.imag) != (v1.imag > p.imag)
        x = v0.real + (p.imag - v0.imag) * ((v1.real - v0.real) / dy)
        inside ^= straddle & (p.real < x)
    return inside


def _segment_to_polygon(a: ComplexArray, b: ComplexArray, verts: ComplexArray) -> FloatArray:
    """Exact distance from segments a-b `(N,)` to the polygon, segment or point `verts`."""
    d = np.full(a.shape, np.inf)
    for v in verts:
        d = np.minimum(d, point_segment_distance(v, a, b))
    if len(verts) == 1:
        return d
    ab = b - a
    n = len(verts)
    side = [_cross(ab, v - a) for v in verts]  # which side of a-b each vertex lies on
    for i in range(n if n >= 3 else 1):
        j = (i + 1) % n
        c, e = verts[i], verts[j]
        d = np.minimum(d, point_segment_distance(a, c, e))
        d = np.minimum(d, point_segment_distance(b, c, e))
        ce = e - c
        # a proper crossing (touching and collinear cases are the distances above, 0 exactly)
        crosses = (_cross(ce, a - c) * _cross(ce, b - c) < 0.0) & (side[i] * side[j] < 0.0)
        d[crosses] = 0.0
    if len(verts) >= 3:
        d[_inside(a, verts)] = 0.0
    return d


def _segment_to_box(a: ComplexArray, b: ComplexArray, shape: Shape) -> FloatArray:
    """Exact distance from segments a-b `(N,)` to a rectangle, in the rectangle's frame: 0 when
    no axis separates them (the two box axes and the segment's normal), else the nearer of the
    end points' distances to the box and the distance from the segment to the box's corner
    that lies furthest toward it (where the nearest point of the segment is inside it, its line
    misses the box, and the nearest point of the box to a line is that corner)."""
    assert shape.box is not None
    hx, hy = shape.box
    to_box = np.conj(shape.axis)
    a = (a - shape.centre) * to_box
    b = (b - shape.centre) * to_box
    d = b - a
    mid = a + 0.5 * d
    dx, dy = np.abs(d.real), np.abs(d.imag)
    n_mid = mid.real * d.imag - mid.imag * d.real  # n . mid, n = (d_y, -d_x)
    apart = (np.abs(mid.real) > hx + 0.5 * dx) | (np.abs(mid.imag) > hy + 0.5 * dy)
    apart |= np.abs(n_mid) > hx * dy + hy * dx
    out = np.minimum(_point_to_box(a, hx, hy), _point_to_box(b, hx, hy))
    # the corner furthest along n toward the segment's line (its side of the box)
    side = np.where(n_mid > 0.0, 1.0, -1.0)
    v = np.where(side * d.imag > 0.0, hx, -hx) + 1j * np.where(side * d.real < 0.0, hy, -hy)
    den = (d * np.conj(d)).real
    t = ((v - a) * np.conj(d)).real / np.where(den > 0.0, den, 1.0)
    t = np.minimum(np.maximum(t, 0.0), 1.0)
    out = np.minimum(out, np.abs(a + t * d - v))
    out[~apart] = 0.0
    return out


def _point_to_box(p: ComplexArray, hx: float, hy: float) -> FloatArray:
    """Distance from points p (box frame) to the box [-hx, hx] x [-hy, hy]; 0 inside."""
    x = np.maximum(np.abs(p.real) - hx, 0.0)
    y = np.maximum(np.abs(p.imag) - hy, 0.0)
    out: FloatArray = np.hypot(x, y)
    return out


def segment_gap(
    a: ComplexArray, b: ComplexArray, shape: Shape, cutoff: float = math.inf
) -> FloatArray:
    """Distance (m) from each segment a-b (same shape arrays) to `shape`, 0 when touching;
    where it is surely beyond `cutoff` m, a lower bound beyond `cutoff` instead."""
    if math.isinf(cutoff):
        near: NDArray[np.bool_] | slice = slice(None)
        bound = np.empty(a.shape)
    else:
        bound = point_segment_distance(shape.centre, a, b) - shape.extent
        near = bound < cutoff
        if not near.any():
            return bound
    if shape.box is not None:
        exact = _segment_to_box(a[near], b[near], shape)
    else:
        exact = _segment_to_polygon(a[near], b[near], shape.verts) - shape.radius
    bound[near] = np.maximum(exact, 0.0)
    return bound


def quad_gap(
    w0: ComplexArray,
    h0: ComplexArray,
    h1: ComplexArray,
    w1: ComplexArray,
    shape: Shape,
    cutoff: float = math.inf,
) -> FloatArray:
    """Distance (m) from the region swept by a segment moving from w0-h0 to w1-h1 (the
    quadrilateral w0 h0 h1 w1) to `shape`; as `segment_gap` beyond `cutoff`."""
    gap = segment_gap(w0, h0, shape, cutoff)
    for a, b in ((h0, h1), (h1, w1), (w1, w0)):
        gap = np.minimum(gap, segment_gap(a, b, shape, cutoff))
    near = gap < cutoff
    if near.any():
        quad = (w0[near], h0[near], h1[near], w1[near])
        inside = inside_quad(shape.verts[0], *quad)
        sub = gap[near]
        sub[inside] = 0.0
        gap[near] = sub
    return gap


def inside_quad(
    p: complex, q0: ComplexArray, q1: ComplexArray, q2: ComplexArray, q3: ComplexArray
) -> NDArray[np.bool_]:
    """Whether the point p lies inside each quadrilateral q0 q1 q2 q3 (even-odd rule, so a
    self-crossing one counts its two triangles)."""
    inside = np.zeros(q0.shape, dtype=bool)
    for u, v in ((q0, q1), (q1, q2), (q2, q3), (q3, q0)):
        straddle = (u.imag > p.imag) != (v.imag > p.imag)
        dy = v.imag - u.imag
        x = u.real + (p.imag - u.imag) * (v.real - u.real) / np.where(dy != 0.0, dy, 1.0)
        inside ^= straddle & (p.real < x)
    return inside


def point_quad_distance(
    p: complex, w0: ComplexArray, h0: ComplexArray, h1: ComplexArray, w1: ComplexArray
) -> FloatArray:
    """Distance (m) from the point p to the region swept by a segment from w0-h0 to w1-h1."""
    d = point_segment_distance(p, w0, h0)
    for a, b in ((h0, h1), (h1, w1), (w1, w0)):
        d = np.minimum(d, point_segment_distance(p, a, b))
    d[inside_quad(p, w0, h0, h1, w1)] = 0.0
    return d
