"""IC-MPC costs over rollouts `(K, T, n)` from `agents.icmpc.dynamics`: reference and paper.

Reference (method.md §4), `ReferenceCost`: given the tick's context (`context(...)`) it exposes
`running(states, V) -> (K, T)` (undiscounted; the planner applies gamma), `terminal(final)
-> (K,)` and `terms(states) -> (J_obs, H)` so the chosen plan's terms can be reported.
J_obs = max(0, -log2(|base - o| / delta)) on the base position; H = the reference posterior's
entropy (bits) at the rollout's object centre, which is rigid with the base (wrist pose and yaw
frozen), with the human's velocity bin and the base heading as the robot's action; terminal
|base_T - g|^2.

Paper (method.md §5), `PaperCost`, a whole-trajectory cost for `Mppi(cost=...)` (`breakdown`
gives its terms): the paper's J = sum_{k=0}^{T} gamma^k J_k(p_{t+k}, u_{t+k}) + J_T(p_{t+T}),
k = 0 the state now with the first sampled action, u_{t+T} (which a T-step plan does not have)
the last action held; J_k = w_obs J_obs + w_ent H with J_obs = max(0, -log2(min_o |p - o| /
delta)) on the stick centre p, as the paper has it (the paper writes log without a base; the
release's log2 is kept), H the paper posterior's entropy at p with the winding numbers of the
trial so far plus the rollout's, the robot's velocity (rollout speed along its heading) and the
person's; J_T = w_goal |p_T - g|^2. The paper's problem keeps the object in the workspace W; its
rollouts must too, or the planner drives where the safety layer's geofence can only refuse
(the base and the stick ends beyond their margins): each rollout state beyond those margins
costs `w_bound` per metre (see `agents.icmpc.paper`, "The paper profile").
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from agents.icmpc import paper, reference
from agents.icmpc.dynamics import COS, PX, PY, SIN, TH, UX, UY, X, Y
from agents.icmpc.mppi import FloatArray
from agents.icmpc.winding import cumulative_winding

__all__ = ["PaperCost", "ReferenceCost", "obstacle_cost"]


def obstacle_cost(xy: FloatArray, obstacles: FloatArray, clearance: float) -> FloatArray:
    """J_obs `(...)` of points `(..., 2)` m against the nearest of obstacles `(m, 2)` m."""
    if obstacles.shape[0] == 0:
        return np.zeros(xy.shape[:-1])
    if obstacles.shape[0] == 1:
        return reference.obstacle_cost(xy, obstacles[0], clearance)
    out: FloatArray = reference.obstacle_cost(xy[..., None, :], obstacles, clearance).max(-1)
    return out


class _Weights:
    def __init__(self, w_obs: float, w_ent: float, w_goal: float, clearance: float) -> None:
        self.w_obs, self.w_ent, self.w_goal = float(w_obs), float(w_ent), float(w_goal)
        self.clearance = float(clearance)
        self.obstacles = np.zeros((0, 2))
        self.goal = np.zeros(2)

    def terms(self, states: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Unweighted running terms `(J_obs, H)`, each `(K, T)`."""
        raise NotImplementedError

    def running(self, states: FloatArray, V: FloatArray) -> FloatArray:
        """w_obs J_obs + w_ent H at every rollout state, `(K, T)`."""
        j_obs, h = self.terms(states)
        cost = j_obs * self.w_obs if self.w_obs != 1.0 else j_obs
        if self.w_ent != 0.0:
            cost = cost + (h * self.w_ent if self.w_ent != 1.0 else h)
        out: FloatArray = cost
        return out


class ReferenceCost(_Weights):
    """The released IC-MPC / Vanilla-MPC cost on base rollouts (`UnicycleRollout`)."""

    def __init__(self, w_obs: float, w_ent: float, w_goal: float, clearance: float) -> None:
        super().__init__(w_obs, w_ent, w_goal, clearance)
        self.obj_in_base = np.zeros(2)
        self.h_bin = reference.action_bin(np.zeros(2))[0]

    def context(
        self,
        obstacles: ArrayLike,
        goal: ArrayLike,
        obj_xy_robot: ArrayLike,
        v_map_human: ArrayLike,
    ) -> None:
        """Obstacles `(m <= 1, 2)` m, goal `(2,)` m, the object centre in the base frame
        `(2,)` m (frozen for the horizon) and the human's velocity `(2,)` m/s (map)."""
        self.obstacles = np.asarray(obstacles, dtype=np.float64).reshape(-1, 2)
        self.goal = np.asarray(goal, dtype=np.float64).reshape(2)
        self.obj_in_base = np.asarray(obj_xy_robot, dtype=np.float64).reshape(2)
        self.h_bin = int(reference.action_bin(np.asarray(v_map_human, dtype=np.float64))[0])

    def object_xy(self, states: FloatArray) -> FloatArray:
        """Object centres `(K, T, 2)` m of base rollouts, the object rigid with the base."""
        x, y, c, s = states[..., X], states[..., Y], states[..., COS], states[..., SIN]
        rx, ry = self.obj_in_base
        out = np.empty(x.shape + (2,))
        out[..., 0] = x + c * rx - s * ry
        out[..., 1] = y + s * rx + c * ry
        return out

    def terms(self, states: FloatArray) -> tuple[FloatArray, FloatArray]:
        j_obs = obstacle_cost(states[..., X : Y + 1], self.obstacles, self.clearance)
        if self.w_ent == 0.0 or self.obstacles.shape[0] == 0:
            return j_obs, np.zeros_like(j_obs)
        h = reference.entropy_of_rollout(
            self.object_xy(states), states[..., TH], self.h_bin, self.obstacles[0], self.goal
        )
        return j_obs, h

    def terminal(self, final: FloatArray) -> FloatArray:
        """w_goal |base_T - g|^2 `(K,)`, m^2."""
        dx, dy = final[:, X] - self.goal[0], final[:, Y] - self.goal[1]
        out: FloatArray = (dx * dx + dy * dy) * self.w_goal
        return out


class PaperCost(_Weights):
    """The paper's object-based cost on stick rollouts (`StickRollout`), a whole-trajectory
    cost for `Mppi(cost=...)` (see the module docstring for the indexing)."""

    def __init__(
        self,
        w_obs: float,
        w_ent: float,
        w_goal: float,
        clearance: float,
        discount: float = 0.95,
        w_bound: float = 0.0,
    ) -> None:
        super().__init__(w_obs, w_ent, w_goal, clearance)
        self.discount = float(discount)
        self.w_bound = float(w_bound)
        self.half_length = 0.0  # m, L/2
        self.p_now = np.zeros(2)
        self.w_now = np.zeros(0)
        self.v_human = np.zeros(2)
        self.heading_now = (1.0, 0.0)
        self.bounds = np.array([-np.inf, np.inf, -np.inf, np.inf])
        self.margins = (0.0, 0.0)

    def context(
        self,
        obstacles: ArrayLike,
        goal: ArrayLike,
        p_now: ArrayLike,
        w_now: ArrayLike,
        v_map_human: ArrayLike,
        stick_length: float,
        heading_now: float,
        bounds: ArrayLike,
        margins: tuple[float, float],
    ) -> None:
        """Obstacles `(m, 2)` m, goal `(2,)` m, the stick centre now `(2,)` m, the trial's
        winding numbers so far `(m,)` turns, the human's velocity `(2,)` m/s (map), the
        stick's length (m), the base heading now (rad), the workspace (x_min, x_max, y_min,
        y_max) m and the margins (base centre, stick ends) m the safety layer keeps inside it.
        """
        self.obstacles = np.asarray(obstacles, dtype=np.float64).reshape(-1, 2)
        self.goal = np.asarray(goal, dtype=np.float64).reshape(2)
        self.p_now = np.asarray(p_now, dtype=np.float64).reshape(2)
        self.w_now = np.asarray(w_now, dtype=np.float64).reshape(self.obstacles.shape[0])
        self.v_human = np.asarray(v_map_human, dtype=np.float64).reshape(2)
        self.half_length = 0.5 * float(stick_length)
        self.heading_now = (float(np.cos(heading_now)), float(np.sin(heading_now)))
        self.bounds = np.asarray(bounds, dtype=np.float64).reshape(4)
        self.margins = (float(margins[0]), float(margins[1]))

    def winding(self, states: FloatArray) -> FloatArray:
        """Winding numbers `(K, T, m)` after each step: the trial's plus the rollout's."""
        return cumulative_winding(states[..., PX : PY + 1], self.obstacles, self.p_now, self.w_now)

    def _indexed(self, states: FloatArray, V: FloatArray) -> tuple[FloatArray, ...]:
        """The paper's k = 0..T: object centres `(K, T+1, 2)`, robot velocities `(K, T+1, 2)`
        (u_k at p_k; u_T = u_(T-1), held) and winding numbers `(K, T+1, m)`."""
        K, T = V.shape[:2]
        p = np.empty((K, T + 1, 2))
        p[:, 0] = self.p_now
        p[:, 1:] = states[..., PX : PY + 1]
        u = np.empty((K, T + 1, 2))
        v = V[..., 0]
        u[:, 0, 0], u[:, 0, 1] = v[:, 0] * self.heading_now[0], v[:, 0] * self.heading_now[1]
        u[:, 1:T, 0], u[:, 1:T, 1] = v[:, 1:] * states[:, :-1, COS], v[:, 1:] * states[:, :-1, SIN]
        u[:, T, 0], u[:, T, 1] = v[:, -1] * states[:, -1, COS], v[:, -1] * states[:, -1, SIN]
        m = self.obstacles.shape[0]
        w = np.empty((K, T + 1, m))
        w[:, 0] = self.w_now
        if m:
            w[:, 1:] = self.winding(states)
        return p, u, w

    def step_terms(self, states: FloatArray, V: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Unweighted running terms `(J_obs, H)` at k = 0..T, each `(K, T+1)`."""
        p, u, w = self._indexed(states, V)
        j_obs = obstacle_cost(p, self.obstacles, self.clearance)
        if self.w_ent == 0.0 or self.obstacles.shape[0] == 0:
            return j_obs, np.zeros_like(j_obs)
        h = paper.entropy_of_rollout(p, u, self.v_human, w, self.obstacles, self.goal)
        return j_obs, h

    def bound_cost(self, states: FloatArray) -> FloatArray:
        """Metres `(K,)` by which the base centre and the stick ends pass the margins the
        safety layer keeps inside the workspace, summed over the rollout's states."""
        x0, x1, y0, y1 = self.bounds
        total = np.zeros(states.shape[0])
        c, hl = states[..., PX : PY + 1], self.half_length
        for xy, margin in (
            (states[..., X : Y + 1], self.margins[0]),
            (c - hl * states[..., UX : UY + 1], self.margins[1]),
            (c + hl * states[..., UX : UY + 1], self.margins[1]),
        ):
            x, y = xy[..., 0], xy[..., 1]
            out = np.maximum(x0 + margin - x, 0.0) + np.maximum(x - x1 + margin, 0.0)
            out += np.maximum(y0 + margin - y, 0.0) + np.maximum(y - y1 + margin, 0.0)
            total += out.sum(axis=-1)
        return total

    def breakdown(self, states: FloatArray, V: FloatArray) -> dict[str, FloatArray]:
        """The weighted, discounted terms of each sample's cost, `(K,)` each: obs, ent, goal,
        bound; their sum is `__call__`."""
        j_obs, h = self.step_terms(states, V)
        disc = self.discount ** np.arange(j_obs.shape[1], dtype=np.float64)
        out = {"obs": self.w_obs * (j_obs @ disc), "ent": self.w_ent * (h @ disc)}
        out["goal"] = self.terminal(states[:, -1])
        out["bound"] = self.w_bound * self.bound_cost(states) if self.w_bound else 0.0 * out["goal"]
        return out

    def __call__(self, states: FloatArray, V: FloatArray) -> FloatArray:
        """Total cost `(K,)`: sum_k=0..T gamma^k (w_obs J_obs + w_ent H) + J_T (+ bound)."""
        parts = self.breakdown(states, V)
        total: FloatArray = parts["obs"] + parts["ent"] + parts["goal"] + parts["bound"]
        return total

    def terminal(self, final: FloatArray) -> FloatArray:
        """w_goal |p_T - g|^2 `(K,)`, m^2, on the stick centre."""
        dx, dy = final[:, PX] - self.goal[0], final[:, PY] - self.goal[1]
        out: FloatArray = (dx * dx + dy * dy) * self.w_goal
        return out
