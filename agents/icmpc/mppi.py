"""Model Predictive Path Integral control (Williams et al. 2017), vectorised in numpy.

The problem is passed in, as in pytorch_mppi: a dynamics model and a cost. One `command(state)`

1. shifts the nominal plan U `(T, m)` one step and puts `u_last` (e.g. the measured command)
   in the freed last slot (warm start);
2. draws K noise sequences eps ~ N(0, Sigma) `(K, T, m)`, clamps the controls
   V = clamp(U + eps, u_min, u_max) and recomputes the noise after clamping, eps = V - U;
3. rolls out `states (K, T, n)`, the states after each of the T steps;
4. costs each sample, S_k = sum_t gamma^t c_kt + phi_k + lambda sum_t U_t' Sigma^-1 eps_kt;
5. weights w_k = softmax(-(S_k - min S) / lambda) and updates U <- U + sum_k w_k eps_k;
6. returns U[0], clamped to the bounds.

With `classes` (a label per sample, e.g. the side it passes each obstacle on) the update of
step 5 averages one class only: the class of the cheapest sample, or the class kept from the
last step while its cheapest sample costs no more than `switch_margin` above the cheapest of
all. Averaging two ways round an obstacle gives a plan between them, straight at it; the
samples of one class average to a plan that goes one way (a homotopy-class choice).

No Python loop over samples. The dynamics is either a per-step function `f(state, u, t)` (a
loop over the T steps) or, faster, a whole-horizon `rollout(state0, V) -> states` that the
caller vectorises over time (cumulative sums for a unicycle).

Non-finite sample costs (NaN, +-inf) get zero weight; if every sample is non-finite
`command` raises `MppiError` and leaves the plan untouched, so a caller (the episode runner)
can stop the robot and record why. The plan is only replaced once a step has succeeded.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

StepFn = Callable[[FloatArray, FloatArray, int], FloatArray]
"""`f(state (K, n), u (K, m), t) -> next state (K, n')`; n' may differ from n on the first step
(a model may add derived components, e.g. the heading's cosine and sine)."""
RolloutFn = Callable[[FloatArray, FloatArray], FloatArray]
"""`rollout(state0 (n,), V (K, T, m)) -> states after each step (K, T, n)`."""
RunningCostFn = Callable[[FloatArray, FloatArray], FloatArray]
"""`running_cost(states (K, T, n), V (K, T, m)) -> (K, T)`, undiscounted per-step costs."""
TerminalCostFn = Callable[[FloatArray], FloatArray]
"""`terminal_cost(final states (K, n)) -> (K,)`."""
CostFn = Callable[[FloatArray, FloatArray], FloatArray]
"""`cost(states (K, T, n), V (K, T, m)) -> (K,)`, a whole-trajectory cost."""
ClassFn = Callable[[FloatArray], NDArray[np.int64]]
"""`classes(states (K, T, n)) -> (K,)` integer labels, called after the cost."""

__all__ = ["ClassFn", "Mppi", "MppiError", "MppiStep", "CostFn", "RolloutFn", "StepFn", "Workspace"]


class MppiError(RuntimeError):
    """A planning step that cannot produce a command (e.g. every sample cost is non-finite)."""


class Workspace:
    """Scratch arrays reused from call to call, by name and shape.

    Planning allocates the same few `(K, T)` arrays at every tick; fresh allocations of a few
    hundred kB are returned to the OS and page-fault on first touch, which costs more than the
    arithmetic. Reusing them keeps a plan's time flat.
    """

    def __init__(self) -> None:
        self._arrays: dict[tuple[str, tuple[int, ...], str], np.ndarray] = {}

    def get(self, name: str, shape: tuple[int, ...], dtype: type = np.float64) -> np.ndarray:
        """An uninitialised array `shape` for `name`, the same one on every call."""
        key = (name, shape, np.dtype(dtype).str)
        a = self._arrays.get(key)
        if a is None:
            a = self._arrays[key] = np.empty(shape, dtype=dtype)
        return a


@dataclass(frozen=True, slots=True)
class MppiStep:
    """What the last `command` saw and did.

    The arrays are the planner's buffers: the next `command` overwrites them (copy to keep).

    Attributes:
        V: sampled controls after clamping, `(K, T, m)`.
        eps: noise after clamping, V - U_shifted, `(K, T, m)`.
        states: rollout states after each step, `(K, T, n)`.
        costs: total cost S_k with the perturbation term, `(K,)` (non-finite entries are +inf).
        perturbation: lambda sum_t U_t' Sigma^-1 eps_kt, `(K,)`.
        weights: softmax weights, `(K,)`, summing to 1 (zero outside the chosen class).
        U_prior: the shifted plan the samples were drawn around, `(T, m)`.
        nonfinite: how many sample costs were non-finite.
    """

    V: FloatArray
    eps: FloatArray
    states: FloatArray
    costs: FloatArray
    perturbation: FloatArray
    weights: FloatArray
    U_prior: FloatArray
    nonfinite: int
    chosen: int | None = None


def _matrix(sigma: ArrayLike) -> FloatArray:
    s = np.asarray(sigma, dtype=np.float64)
    if s.ndim == 1:
        s = np.diag(s)
    if s.ndim != 2 or s.shape[0] != s.shape[1]:
        raise ValueError(f"noise_sigma: expected (m,) variances or an (m, m) matrix, got {s.shape}")
    if not np.allclose(s, s.T):
        raise ValueError("noise_sigma: expected a symmetric covariance matrix")
    return s


class Mppi:
    """Sampling MPC over K samples x T steps with control bounds and a warm-started plan.

    Args:
        noise_sigma: control noise covariance Sigma, `(m, m)`, or its diagonal `(m,)`
            (units of the controls squared).
        samples: K. horizon: T.
        temperature: lambda > 0, in cost units.
        u_min, u_max: control bounds `(m,)`; None for unbounded.
        dynamics: per-step model (see `StepFn`); or
        rollout: whole-horizon model (see `RolloutFn`); exactly one of the two.
        running_cost: per-step costs `(K, T)`, discounted by `discount`**t (t = 0 .. T-1);
        terminal_cost: cost of the final state `(K,)`, not discounted; or
        cost: a whole-trajectory cost `(K,)` instead of the running/terminal pair.
        discount: gamma in (0, 1] on the running cost.
        rng: the only source of randomness.
        U_init: initial plan `(T, m)`; default one draw from N(0, Sigma) per step, unclamped.
        u_init: control appended by the shift when `command` gets no `u_last`; default zeros.
        classes: labels of the samples `(K,)` from their rollouts; the update averages one
            class (see the module's docstring). None: every sample.
        switch_margin: cost units; the kept class stays while its best is within this of the
            best of all.
    """

    def __init__(
        self,
        noise_sigma: ArrayLike,
        samples: int,
        horizon: int,
        rng: np.random.Generator,
        *,
        temperature: float = 1.0,
        u_min: ArrayLike | None = None,
        u_max: ArrayLike | None = None,
        dynamics: StepFn | None = None,
        rollout: RolloutFn | None = None,
        running_cost: RunningCostFn | None = None,
        terminal_cost: TerminalCostFn | None = None,
        cost: CostFn | None = None,
        discount: float = 1.0,
        U_init: ArrayLike | None = None,
        u_init: ArrayLike | None = None,
        classes: ClassFn | None = None,
        switch_margin: float = 0.0,
    ) -> None:
        self.sigma = _matrix(noise_sigma)
        m = self.sigma.shape[0]
        if samples < 1 or horizon < 1:
            raise ValueError(f"samples and horizon: expected >= 1, got {samples}, {horizon}")
        if not temperature > 0:
            raise ValueError(f"temperature: expected lambda > 0, got {temperature}")
        if not 0 < discount <= 1:
            raise ValueError(f"discount: expected gamma in (0, 1], got {discount}")
        if (dynamics is None) == (rollout is None):
            raise ValueError("pass exactly one of dynamics (per step) or rollout (whole horizon)")
        if (cost is None) == (running_cost is None and terminal_cost is None):
            raise ValueError("pass either cost or running_cost/terminal_cost")
        self.K, self.T, self.m = int(samples), int(horizon), m
        self.lam, self.gamma, self.rng = float(temperature), float(discount), rng
        self.sigma_inv = np.linalg.inv(self.sigma)
        diag = np.diag(self.sigma)
        self._diagonal = bool(np.all(self.sigma == np.diag(diag)))
        self._noise_std = np.sqrt(diag)
        self._noise_chol = np.linalg.cholesky(self.sigma)
        self.u_min = None if u_min is None else np.broadcast_to(np.asarray(u_min, float), (m,))
        self.u_max = None if u_max is None else np.broadcast_to(np.asarray(u_max, float), (m,))
        if self.u_min is not None and self.u_max is not None and np.any(self.u_min > self.u_max):
            raise ValueError(f"control bounds: expected u_min <= u_max, got {u_min!r}, {u_max!r}")
        self.dynamics, self.rollout_fn = dynamics, rollout
        self.running_cost, self.terminal_cost, self.cost = running_cost, terminal_cost, cost
        self.discounts = self.gamma ** np.arange(self.T, dtype=np.float64)
        self.u_init = np.zeros(m) if u_init is None else np.asarray(u_init, float).reshape(m)
        if not switch_margin >= 0:
            raise ValueError(f"switch_margin: expected a cost >= 0, got {switch_margin}")
        self.classes, self.switch_margin = classes, float(switch_margin)
        self.kept: int | None = None
        self.U: FloatArray = np.zeros((self.T, m))
        self.last: MppiStep | None = None
        self._ws = Workspace()
        self.reset(U_init)

    def reset(self, U_init: ArrayLike | None = None) -> None:
        """Forget the plan: `U_init` `(T, m)`, or one fresh draw from N(0, Sigma)."""
        if U_init is None:
            self.U = self._noise(1)[0]
        else:
            U = np.asarray(U_init, dtype=np.float64)
            if U.shape != (self.T, self.m):
                raise ValueError(f"U_init: expected shape {(self.T, self.m)}, got {U.shape}")
            self.U = U.copy()
        self.last = None
        self.kept = None

    def _noise(self, k: int, buf: FloatArray | None = None) -> FloatArray:
        """`k` noise sequences `(k, T, m)` ~ N(0, Sigma), drawn into `buf` when given."""
        if buf is None:
            buf = self.rng.standard_normal((k, self.T, self.m))
        else:
            self.rng.standard_normal(out=buf)
        if self._diagonal:
            buf *= self._noise_std
            return buf
        out: FloatArray = buf @ self._noise_chol.T
        return out

    def clamp(self, u: FloatArray) -> FloatArray:
        """Controls `(..., m)` clamped to the bounds (a new array)."""
        if self.u_min is None and self.u_max is None:
            return np.array(u, dtype=np.float64)
        out: FloatArray = np.clip(u, self.u_min, self.u_max)
        return out

    def shifted(self, u_last: ArrayLike | None = None) -> FloatArray:
        """The plan shifted one step with `u_last` (default `u_init`) appended; `(T, m)`."""
        U = np.empty_like(self.U)
        U[:-1] = self.U[1:]
        U[-1] = self.u_init if u_last is None else np.asarray(u_last, dtype=np.float64)
        return U

    def rollout(self, state: ArrayLike, V: FloatArray) -> FloatArray:
        """States after each step `(K, T, n)` from `state` `(n,)` under controls V `(K, T, m)`."""
        s0 = np.asarray(state, dtype=np.float64)
        if self.rollout_fn is not None:
            return self.rollout_fn(s0, V)
        assert self.dynamics is not None
        s = np.broadcast_to(s0, (V.shape[0],) + s0.shape[-1:]).copy()
        out = []
        for t in range(V.shape[1]):
            s = self.dynamics(s, V[:, t], t)
            out.append(s)
        return np.stack(out, axis=1)

    def trajectory_costs(self, states: FloatArray, V: FloatArray) -> FloatArray:
        """Cost of each trajectory `(K,)` without the perturbation term (discount applied)."""
        if self.cost is not None:
            return np.asarray(self.cost(states, V), dtype=np.float64).reshape(V.shape[0])
        total = np.zeros(V.shape[0])
        if self.running_cost is not None:
            c = np.asarray(self.running_cost(states, V), dtype=np.float64)
            total += c @ self.discounts if self.gamma != 1.0 else c.sum(axis=1)
        if self.terminal_cost is not None:
            total += np.asarray(self.terminal_cost(states[:, -1]), dtype=np.float64)
        return total

    def command(self, state: ArrayLike, u_last: ArrayLike | None = None) -> FloatArray:
        """One MPPI step from `state` `(n,)`; returns the first control `(m,)`, within bounds.

        `u_last` `(m,)` fills the last slot of the shifted plan (the measured command in the
        reference IC-MPC); default `u_init`. Raises `MppiError` when no sample has a finite
        cost; the plan is then left as it was.
        """
        self.last = None
        K, shape = self.K, (self.K, self.T, self.m)
        U = self.shifted(u_last)
        V = self._noise(K, self._ws.get("V", shape))
        V += U
        if self.u_min is not None or self.u_max is not None:
            np.clip(V, self.u_min, self.u_max, out=V)
        eps = np.subtract(V, U, out=self._ws.get("eps", shape))
        states = self.rollout(state, V)
        perturbation = eps.reshape(self.K, -1) @ (self.lam * (U @ self.sigma_inv)).reshape(-1)
        with np.errstate(invalid="ignore", over="ignore"):
            costs = self.trajectory_costs(states, V) + perturbation
        finite = np.isfinite(costs)
        nonfinite = int(self.K - np.count_nonzero(finite))
        if nonfinite == self.K:
            raise MppiError(f"all {self.K} MPPI sample costs are non-finite (NaN or inf)")
        if nonfinite:
            costs = np.where(finite, costs, np.inf)
        w = np.exp(-(costs - costs.min()) / self.lam)
        chosen = None
        if self.classes is not None:
            labels = np.asarray(self.classes(states))
            chosen = self._choose(labels, costs)
            w[labels != chosen] = 0.0
        w /= w.sum()
        U_new = U + (w @ eps.reshape(self.K, -1)).reshape(self.T, self.m)
        if not np.all(np.isfinite(U_new)):
            raise MppiError("the MPPI update is non-finite (a NaN control or state)")
        self.U, self.kept = U_new, chosen
        self.last = MppiStep(V, eps, states, costs, perturbation, w, U, nonfinite, chosen)
        return self.clamp(U_new[0])

    def _choose(self, labels: NDArray[np.int64], costs: FloatArray) -> int:
        """The class the update averages: the cheapest sample's, or the kept one if its best
        is within `switch_margin` of it (labels `(K,)`, costs `(K,)` with +inf for none)."""
        best = int(labels[int(np.argmin(costs))])
        if self.kept is None or self.kept == best:
            return best
        mine = costs[labels == self.kept]
        if mine.size and mine.min() <= costs.min() + self.switch_margin:
            return self.kept
        return best

    def plan_rollout(self, state: ArrayLike) -> FloatArray:
        """States `(T, n)` along the current plan U (clamped) from `state` `(n,)`."""
        return self.rollout(state, self.clamp(self.U)[None])[0]
