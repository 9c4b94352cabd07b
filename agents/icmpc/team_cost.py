"""The carry profile's cost on team rollouts (`agents.icmpc.team.TeamRollout`).

A whole-trajectory cost `(K,)` for `Mppi(cost=...)` on what can hit something, per step t of
`dt` s (the motion from the state before the step, the state now for t = 0, to the state after):

* clearance: the gaps (m) from each obstacle of the scene to the region the stick sweeps over
  the step (less its radius), to the path of the base centre (less `base_radius`) and to the
  path of the person's end (less `person_radius`), each costed as the paper's
  max(0, -log2(gap / clearance)) per second; a gap below `hit_gap` is a collision and costs
  `c_hit` (the trial would end there);
* workspace: the depth (m) of the base centre and both stick ends inside the workspace; each
  costs e^2 per second, e = (margin + band - depth) / band once within `band` of its margin,
  the margins being where the safety layer's geofence acts (base centre 0 m, stick ends
  0.05 m); passing the margin costs `c_fence` per step and a stick end outside the workspace
  (the trial is lost) `c_hit`;
* entropy: H (bits) of the paper's posterior (`agents.icmpc.paper`) at the stick centre before
  the step, with the winding numbers of the trial so far plus the rollout's, the base's
  velocity over the step as the robot's action and the person's end's velocity over the step as
  the person's, per second;
* goal: the trial ends at the first step whose swept stick comes within the goal region (the
  scene's goal radius less `goal_margin`: any point of the stick); nothing after it counts.
  Each step before it costs `w_time` per second and a sample that never gets there the
  distance (m) from its last stick to the goal region, `w_goal` per m (the time to walk it).

All running terms are weighted, multiplied by gamma^t and summed until the goal; `breakdown`
reports them by kind (obs: clearance and collisions, bound: workspace, ent, goal: time and
distance).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from agents.icmpc import paper
from agents.icmpc._common import IntArray, binary_entropy_bits
from agents.icmpc.clearance import (
    ComplexArray,
    Shape,
    inside_quad,
    point_quad_distance,
    point_segment_distance,
    segment_gap,
)
from agents.icmpc.mppi import FloatArray, Workspace
from agents.icmpc.team import COS, HVX, HVY, HX, HY, PX, PY, SIN, UX, UY, VB, X, Y
from agents.icmpc.winding import PASSED_AT, cumulative_winding

__all__ = ["CHUNK", "TeamCost", "TeamWeights"]

CHUNK = 6000  # rollout states per block of the cost (a few hundred kB of temporaries)


@dataclass(frozen=True, slots=True)
class TeamWeights:
    """The carry cost's weights and sizes (`IcmpcConfig` holds them with their units)."""

    dt: float  # s
    w_obs: float  # per s at one unit of J_obs
    w_ent: float  # per bit per s
    w_time: float  # per s before the goal
    w_goal: float  # per m left to the goal region
    w_bound: float  # per s at e = 1
    clearance: float  # m
    hit_gap: float  # m
    c_hit: float  # per step
    c_fence: float  # per step
    band: float  # m
    goal_margin: float  # m
    discount: float  # per step
    base_radius: float  # m
    person_radius: float  # m
    stick_radius: float  # m


def _turn_angle(z: ComplexArray) -> FloatArray:
    """The angle (rad) of each z, as np.angle: arctan(imag / real) where real > 0 (a step of
    the stick centre turns it by less than a quarter turn about an obstacle, nearly always),
    arctan2 elsewhere; the one-argument arctangent costs a fraction of the two-argument one."""
    re, im = z.real, z.imag
    ahead = re > 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        out: FloatArray = np.arctan(im / re)
    if not ahead.all():
        back = ~ahead
        out[back] = np.arctan2(im[back], re[back])
    return out


class TeamCost:
    """See the module docstring. Set `context(...)` before each plan."""

    def __init__(self, weights: TeamWeights, shapes: tuple[Shape, ...]) -> None:
        self.k = weights
        self.shapes = shapes
        self.obstacles = np.zeros((0, 2))
        self.goal, self.goal_radius = 0j, 0.0
        self.bounds = (-math.inf, math.inf, -math.inf, math.inf)
        self.margins = (0.0, 0.0)
        self.s0 = np.zeros(HY + 1)
        self.length = 1.0
        self.wrist_offset = 0.0
        self.w_now = np.zeros(0)
        self._path: tuple[ComplexArray, FloatArray] = (np.zeros(0, complex), np.zeros(0))
        self._costed: tuple[FloatArray | None, dict[str, ComplexArray]] = (None, {})
        self._turns: dict[int, FloatArray] = {}
        self._ws = Workspace()

    def context(
        self,
        s0: ArrayLike,
        obstacles: ArrayLike,
        w_now: ArrayLike,
        goal: ArrayLike,
        goal_radius: float,
        stick_length: float,
        bounds: tuple[float, float, float, float],
        margins: tuple[float, float],
        wrist_offset: float = 0.0,
    ) -> None:
        """The team now (a `TeamRollout` state), the obstacle centres `(m, 2)` m and the
        trial's winding numbers `(m,)`, the goal (m) and its radius (m), the stick's length
        (m), the workspace (x_min, x_max, y_min, y_max) m and the margins (base centre, stick
        ends) m where the geofence acts, and the wrist's distance from the base centre, m."""
        self.s0 = np.asarray(s0, dtype=np.float64)
        self.obstacles = np.asarray(obstacles, dtype=np.float64).reshape(-1, 2)
        self.w_now = np.asarray(w_now, dtype=np.float64).reshape(self.obstacles.shape[0])
        g = np.asarray(goal, dtype=np.float64).reshape(2)
        self.goal, self.goal_radius = complex(g[0], g[1]), float(goal_radius)
        self.length = float(stick_length)
        self.wrist_offset = float(wrist_offset)
        self.bounds = tuple(float(b) for b in bounds)  # type: ignore[assignment]
        self.margins = (float(margins[0]), float(margins[1]))

    def _points(self, states: FloatArray) -> dict[str, ComplexArray]:
        """Base centre (b), person's end (h), wrist end (w) and stick centre (p) before (0) and
        after (1) each step, complex `(K, T)` (buffers reused from call to call)."""
        s0, L = self.s0, self.length
        K, T = states.shape[:2]
        out: dict[str, ComplexArray] = {}
        for name, (ix, iy) in (("b", (X, Y)), ("h", (HX, HY)), ("p", (PX, PY)), ("u", (UX, UY))):
            p1 = self._ws.get(name + "1", (K, T), np.complex128)
            p1.real, p1.imag = states[..., ix], states[..., iy]
            p0 = self._ws.get(name + "0", (K, T), np.complex128)
            p0[:, 0] = complex(s0[ix], s0[iy])
            p0[:, 1:] = p1[:, :-1]
            out[name + "0"], out[name + "1"] = p0, p1
        for k in ("0", "1"):
            w = np.multiply(out["u" + k], -L, out=self._ws.get("w" + k, (K, T), np.complex128))
            out["w" + k] = np.add(w, out["h" + k], out=w)
        # the stick centre's path over each step, flat: its midpoint and half its length (m),
        # shared by the lower bounds of `_near_path`
        p0, p1 = out["p0"].reshape(-1), out["p1"].reshape(-1)
        self._path = (0.5 * (p0 + p1), 0.5 * np.abs(p1 - p0))
        self._costed, self._turns = (states, out), {}
        return out

    def _turn_angles(self, pts: dict[str, ComplexArray], j: int) -> FloatArray:
        """The angle (rad) the stick centre turns about obstacle j over each step `(K, T)` of
        the last `_points`, computed once for the entropy and the sides alike."""
        got = self._turns.get(j)
        if got is None:
            o = complex(self.obstacles[j, 0], self.obstacles[j, 1])
            got = self._turns[j] = _turn_angle((pts["p1"] - o) * np.conj(pts["p0"] - o))
        return got

    def _near_path(self, c: complex, reach: float) -> IntArray:
        """`_near` for the stick centre's path over each step of the last `_points`: flat
        indices of the steps that may come within `reach` m of the point c."""
        mid, half = self._path
        out: IntArray = np.flatnonzero(np.abs(mid - c) - half < reach)
        return out

    def _near(self, a: ComplexArray, b: ComplexArray, c: complex, reach: float) -> IntArray:
        """Indices of the segments a-b (flat) that may come within `reach` m of the point c:
        the distance from c to the midpoint less half the length is a lower bound."""
        bound = np.abs(0.5 * (a + b) - c) - 0.5 * np.abs(b - a)
        out: IntArray = np.flatnonzero(bound < reach)
        return out

    def _family(
        self, a: ComplexArray, b: ComplexArray, shape: Shape, reach: float, where: IntArray
    ) -> FloatArray:
        """Gaps (m) from segments a-b to `shape`, exact where they may be below `reach`, +inf
        elsewhere and outside the flat indices `where`; same shape as a."""
        out = np.full(a.shape, np.inf)
        fa, fb, fo = a.reshape(-1)[where], b.reshape(-1)[where], out.reshape(-1)
        at = self._near(fa, fb, shape.centre, reach + shape.extent)
        if at.size:  # then the distance from the centre, then the exact gap where it counts
            fo[where[at]] = segment_gap(fa[at], fb[at], shape, reach)
        return out

    def _clearance(self, pts: dict[str, ComplexArray]) -> tuple[FloatArray, FloatArray]:
        """J_obs summed over stick, base and person `(K, T)`, and collisions (0/1) `(K, T)`.

        The stick's swept region over step t is bounded by the stick before and after it and
        the paths of its two ends: four segment families, the stick's shared by neighbouring
        steps and the person's end's path shared with the person's body. Only steps whose
        stick centre comes within reach of the whole team (the base is at most L/2 + |wrist|
        from it) are measured."""
        k, half = self.k, 0.5 * self.length
        K, T = pts["b1"].shape
        j, hit = np.zeros((K, T)), np.zeros((K, T), dtype=bool)
        w = np.concatenate([pts["w0"][:, :1], pts["w1"]], axis=1)
        h = np.concatenate([pts["h0"][:, :1], pts["h1"]], axis=1)
        reach_s, reach_p = k.clearance + k.stick_radius, k.clearance + k.person_radius
        reach_b = k.clearance + k.base_radius
        team = half + max(reach_s, reach_p, self.wrist_offset + reach_b)
        for shape in self.shapes:
            steps = self._near_path(shape.centre, team + shape.extent)
            if steps.size == 0:
                continue
            at = np.zeros((K, T + 1), dtype=bool)  # the stick before and after those steps
            at.reshape(-1)[steps + steps // T] = True
            at.reshape(-1)[steps + steps // T + 1] = True
            on = self._family(w, h, shape, reach_s, np.flatnonzero(at))
            quad = np.minimum(on[:, :-1], on[:, 1:])
            quad = np.minimum(quad, self._family(pts["w0"], pts["w1"], shape, reach_s, steps))
            person = self._family(pts["h0"], pts["h1"], shape, max(reach_s, reach_p), steps)
            quad = np.minimum(quad, person)
            self._inside(quad, pts, shape, steps, reach_s)
            base = self._family(pts["b0"], pts["b1"], shape, reach_b, steps)
            for gap in (quad - k.stick_radius, person - k.person_radius, base - k.base_radius):
                close = gap < k.clearance
                if close.any():
                    j[close] -= np.log2(np.maximum(gap[close], k.hit_gap) * (1.0 / k.clearance))
                    hit |= gap < k.hit_gap
        return j, hit.astype(np.float64)

    def _inside(
        self,
        quad: FloatArray,
        pts: dict[str, ComplexArray],
        shape: Shape,
        steps: IntArray,
        reach: float,
    ) -> None:
        """Zero the gaps of `quad` `(K, T)` where the shape lies inside the region swept over
        the step (its edges all clear of it), for the flat `steps` that may reach it. A shape
        inside is nearer to an edge than the region is wide: so only steps with an edge within
        `reach` (a finite gap) or an end sweeping more than 2 `reach` are tested."""
        fq = quad.reshape(-1)
        gap = fq[steps]
        maybe = (gap > 0.0) & np.isfinite(gap)
        far = steps[np.isinf(gap)]
        if far.size:  # rare: a fast swing whose edges all stay beyond reach
            sweep = np.maximum(
                np.abs(pts["h1"].reshape(-1)[far] - pts["h0"].reshape(-1)[far]),
                np.abs(pts["w1"].reshape(-1)[far] - pts["w0"].reshape(-1)[far]),
            )
            maybe[np.isinf(gap)] = sweep > 2.0 * reach
        at = steps[maybe]
        if at.size:
            corners = (pts[name].reshape(-1)[at] for name in ("w0", "h0", "h1", "w1"))
            fq[at[inside_quad(complex(shape.verts[0]), *corners)]] = 0.0

    def _bound(self, pts: dict[str, ComplexArray]) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Workspace terms after each step `(K, T)`: sum of e^2, fence (0/1), outside (0/1)."""
        k, (x0, x1, y0, y1) = self.k, self.bounds
        soft = np.zeros(pts["b1"].shape)
        fence = np.zeros(pts["b1"].shape, dtype=bool)
        out = np.zeros(pts["b1"].shape, dtype=bool)
        mb, ms = self.margins
        for name, margin in (("b1", mb), ("w1", ms), ("h1", ms)):
            x, y = pts[name].real, pts[name].imag
            depth = np.minimum(np.minimum(x - x0, x1 - x), np.minimum(y - y0, y1 - y))
            e = np.maximum(margin + k.band - depth, 0.0) * (1.0 / k.band)
            soft += e * e
            fence |= depth < margin
            if name != "b1":
                out |= depth < 0.0
        return soft, fence.astype(np.float64), out.astype(np.float64)

    def _goal(self, pts: dict[str, ComplexArray]) -> tuple[FloatArray, FloatArray]:
        """Steps that count `(K, T)` (1 up to and including the first at the goal) and the
        terminal distance `(K,)` m of samples that never get there (0 for those that do)."""
        reach = self.goal_radius - self.k.goal_margin
        at = np.zeros(pts["p1"].shape, dtype=bool)
        flat = {name: pts[name].reshape(-1) for name in ("w0", "h0", "h1", "w1", "p0", "p1")}
        near = self._near_path(self.goal, reach + 0.5 * self.length)
        if near.size:
            quad = (flat[name][near] for name in ("w0", "h0", "h1", "w1"))
            at.reshape(-1)[near] = point_quad_distance(self.goal, *quad) <= reach
        before: IntArray = np.cumsum(at, axis=1) - at  # goal steps before this one
        live: FloatArray = (before == 0).astype(np.float64)
        last = point_segment_distance(self.goal, pts["w1"][:, -1], pts["h1"][:, -1])
        left = np.where(at.any(axis=1), 0.0, np.maximum(last - reach, 0.0))
        return live, left

    def _entropy(self, states: FloatArray, pts: dict[str, ComplexArray]) -> FloatArray:
        """H (bits) `(K, T)` at the stick centre before each step, actions over the step."""
        m = self.obstacles.shape[0]
        K, T = states.shape[:2]
        if m == 0 or self.k.w_ent == 0.0:
            return np.zeros((K, T))
        s = np.empty((K, T), dtype=np.complex128)  # a_r + a_h, the two velocities, m/s
        s.real = states[..., VB] * states[..., COS] + states[..., HVX]
        s.imag = states[..., VB] * states[..., SIN] + states[..., HVY]
        if m > 1:
            return self._entropy_general(states, s)
        o = complex(self.obstacles[0, 0], self.obstacles[0, 1])
        r0 = pts["p0"] - o
        inc = self._turn_angles(pts, 0) * (1.0 / (2.0 * math.pi))
        w0 = np.cumsum(inc, axis=1)
        w0 -= inc
        w0 += self.w_now[0]  # the winding number before each step
        out = np.zeros((K, T))
        live = np.abs(w0) < PASSED_AT  # passed: the prior is one-hot, H = 0
        if live.any():
            # log-odds LEFT:RIGHT of the evidence, kappa s . (mu_L - mu_R), mu = R(+-60) (o - p)
            d = (-paper.KAPPA * 2.0 * math.sin(math.pi / 3.0)) * (np.conj(r0[live]) * s[live]).imag
            wl = w0[live]
            pl, pr = 0.5 - 2.0 * wl, 0.5 + 2.0 * wl
            with np.errstate(over="ignore"):
                out[live] = binary_entropy_bits(pl / (pl + pr * np.exp(-d)))
        return out

    def _entropy_general(self, states: FloatArray, s: ComplexArray) -> FloatArray:
        """`_entropy` for several obstacles, through `paper.entropy_of_rollout`."""
        K, T = states.shape[:2]
        m = self.obstacles.shape[0]
        p1 = states[..., PX : PY + 1]
        p = np.empty_like(p1)
        p[:, 0] = self.s0[PX : PY + 1]
        p[:, 1:] = p1[:, :-1]
        w = np.empty((K, T, m))
        w[:, 0] = self.w_now
        w[:, 1:] = cumulative_winding(p1[:, :-1], self.obstacles, self.s0[PX : PY + 1], self.w_now)
        both = np.stack([s.real, s.imag], axis=-1)
        goal = np.array([self.goal.real, self.goal.imag])
        out: FloatArray = paper.entropy_of_rollout(p, both, np.zeros(2), w, self.obstacles, goal)
        return out

    def sides(self, states: FloatArray) -> IntArray:
        """The side of the active obstacle (the nearest not yet passed, as the paper's
        likelihood has it) each rollout passes `(K,)`: 1 where the stick centre's winding number
        about it at the horizon's end (the trial's so far plus the rollout's) is >= 0 (RIGHT),
        0 where it is < 0 (LEFT); all 0 once every obstacle is passed (`Mppi(classes=...)`)."""
        p0 = self.s0[PX : PY + 1]
        j = int(paper.active_obstacle(p0, self.w_now, self.obstacles)[0]) if len(self.w_now) else -1
        if j < 0:
            return np.zeros(states.shape[0], dtype=np.int64)
        costed, pts = self._costed
        if states is not costed:  # the planner asks right after costing the same rollouts
            pts = self._points(states)
        turns = self._turn_angles(pts, j).sum(axis=1) * (0.5 / math.pi)
        out: IntArray = (turns + self.w_now[j] >= 0.0).astype(np.int64)
        return out

    def breakdown(self, states: FloatArray, V: FloatArray) -> dict[str, FloatArray]:
        """The weighted terms of each sample's cost, `(K,)` each: obs, bound, ent, goal."""
        k = self.k
        pts = self._points(states)
        live, left = self._goal(pts)
        T = live.shape[1]
        live *= k.discount ** np.arange(T, dtype=np.float64) if k.discount != 1.0 else 1.0
        j, hit = self._clearance(pts)
        soft, fence, outside = self._bound(pts)
        obs = ((k.w_obs * k.dt) * j + k.c_hit * hit) * live
        bound = ((k.w_bound * k.dt) * soft + k.c_fence * fence + k.c_hit * outside) * live
        ent = (k.w_ent * k.dt) * self._entropy(states, pts) * live
        goal = (k.w_time * k.dt) * (live > 0.0).sum(axis=1) + k.w_goal * left
        return {
            "obs": obs.sum(axis=1),
            "bound": bound.sum(axis=1),
            "ent": ent.sum(axis=1),
            "goal": goal,
        }

    def __call__(self, states: FloatArray, V: FloatArray) -> FloatArray:
        """Total cost `(K,)`, the sum of `breakdown`."""
        parts = self.breakdown(states, V)
        total: FloatArray = parts["obs"] + parts["bound"] + parts["ent"] + parts["goal"]
        return total
