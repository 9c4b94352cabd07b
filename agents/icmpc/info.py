"""What an IC-MPC tick reports: the entries of `Decision.info` beside the command.

`belief_info` fills the belief entries, present on every tick (also when the stop rule fires);
`plan_info` adds the chosen plan, a subset of the samples and the plan's cost terms once MPPI
has run. `IcmpcAgent.act` adds `plan_ms`. Nothing here feeds back into the plan.

`Decision.info` keys (stable; the HUD and the recorder read them):
    profile            "reference", "paper" or "carry"
    strategies         labels of the strategies, e.g. ("LEFT", "RIGHT")
    posterior          P over the strategies now, tuple of floats (robot action: its unit
                       heading in the reference profile, its velocity in the others)
    entropy_bits       H of that posterior, bits
    mode, mode_index   the most likely strategy (label, index); ties go to the lower index
    winding            winding numbers of the object's path so far, tuple (m,), turns
    v_human            the person's estimated velocity used by the plan, (vx, vy) m/s, map
    stopped            True when the stop rule fired (no plan this tick)
    plan_u             the plan U after the update, (T, 2) (v m/s, omega rad/s)
    plan_xy            the plan's positions after each step, (T, 2) m: the base (reference)
                       or the stick centre (paper, carry); plan_frame says which
    rollouts_xy        the first `show_rollouts` samples (an unbiased subset), (k, T, 2) m
    rollout_costs      their total costs S_k, (k,); rollout_weights their weights, (k,)
    cost_obs, cost_ent the chosen plan's weighted (and discounted) running terms
    cost_bound         paper and carry: its workspace term (see their costs)
    cost_goal          its weighted terminal term; cost_perturbation the weighted mean of the
                       samples' perturbation costs (equal to that of the update); cost_total
    nonfinite_costs    samples whose cost was NaN or inf this tick (they get zero weight)
    plan_ms            time spent in `act`, ms (time.perf_counter; never used to decide)
    debug_keys         the entries a recording keeps only with --debug (`DEBUG_KEYS`)

`agents.icmpc.controller` re-exports `DEBUG_KEYS`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from agents.icmpc import reference
from agents.icmpc.config import IcmpcConfig
from agents.icmpc.costs import PaperCost, ReferenceCost
from agents.icmpc.dynamics import PX
from agents.icmpc.mppi import FloatArray, Mppi
from agents.icmpc.team_cost import TeamCost

__all__ = ["DEBUG_KEYS", "belief_info", "plan_info"]

# heavy entries a recording keeps only with --debug: without rollouts_xy the samples' costs
# and weights mean little, and plan_u follows from plan_xy for analysis purposes
DEBUG_KEYS = ("plan_u", "rollouts_xy", "rollout_costs", "rollout_weights")
OWN = ("obs", "ent", "goal")  # the terms every profile reports as cost_obs, cost_ent, cost_goal


def belief_info(
    profile: str,
    labels: tuple[str, ...],
    post: FloatArray,
    w_now: FloatArray,
    v_h: tuple[float, float],
) -> dict[str, Any]:
    """The belief entries of `Decision.info`, with `stopped` False.

    Args:
        profile: "reference", "paper" or "carry". labels: the strategies' labels, `(2^m,)`.
        post: the posterior over the strategies now, `(2^m,)`.
        w_now: the winding numbers of the object's path so far, `(m,)` turns.
        v_h: the person's velocity used by the plan, (vx, vy) m/s, map frame.
    """
    k = int(np.argmax(post))
    h = float(reference.entropy_bits(post[None])[0])
    return {
        "profile": profile,
        "strategies": labels,
        "posterior": tuple(float(p) for p in post),
        "entropy_bits": h,
        "mode": labels[k],
        "mode_index": k,
        "winding": tuple(float(w) for w in w_now),
        "v_human": (float(v_h[0]), float(v_h[1])),
        "stopped": False,
    }


def plan_info(
    mppi: Mppi, cost: PaperCost | ReferenceCost | TeamCost, cfg: IcmpcConfig, state0: FloatArray
) -> dict[str, Any]:
    """The chosen plan, a subset of the samples and the plan's cost terms, after `mppi.command`.

    Args:
        mppi: the planner, right after its update this tick (`mppi.last` set).
        cost: the cost it planned with, its context set for this tick.
        cfg: the planner's parameters (weights, profile, `show_rollouts`).
        state0: the rollout's start state this tick, `(3,)` (x m, y m, theta rad).
    """
    assert mppi.last is not None
    step = mppi.last
    xy = slice(0, 2) if cfg.profile == "reference" else slice(PX, PX + 2)
    plan = mppi.plan_rollout(state0)[None]
    if isinstance(cost, ReferenceCost):
        j_obs, h = cost.terms(plan)
        disc = mppi.discounts
        cost_obs = cfg.w_obs * float(j_obs[0] @ disc)
        cost_ent = cfg.w_ent * float(h[0] @ disc) if cfg.w_ent else 0.0
        cost_goal = float(cost.terminal(plan[:, -1])[0])
        extra = {}
    else:
        parts = cost.breakdown(plan, mppi.clamp(mppi.U)[None])
        cost_obs, cost_ent, cost_goal = (float(parts[k][0]) for k in ("obs", "ent", "goal"))
        extra = {f"cost_{k}": float(v[0]) for k, v in parts.items() if k not in OWN}
    cost_pert = float(step.weights @ step.perturbation)
    k = min(cfg.show_rollouts, mppi.K)
    return {
        "plan_u": mppi.U.copy(),
        "plan_xy": plan[0, :, xy].copy(),
        "plan_frame": "base" if cfg.profile == "reference" else "object",
        "rollouts_xy": step.states[:k, :, xy].copy(),
        "rollout_costs": step.costs[:k].copy(),
        "rollout_weights": step.weights[:k].copy(),
        "cost_obs": cost_obs,
        "cost_ent": cost_ent,
        "cost_goal": cost_goal,
        "cost_perturbation": cost_pert,
        **extra,
        "cost_total": cost_obs + cost_ent + cost_goal + cost_pert + sum(extra.values()),
        "nonfinite_costs": step.nonfinite,
        "debug_keys": DEBUG_KEYS,
    }
