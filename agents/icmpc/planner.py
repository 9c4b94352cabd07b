"""The MPPI planner of each IC-MPC profile: its rollout model, its cost and the `Mppi` over them.

`build_planner(cfg, scene, rng)` is what `IcmpcAgent.reset` builds a trial's planner with;
`team_weights(cfg)` the carry cost's weights (also on live retuning).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from agents.icmpc.clearance import scene_shapes
from agents.icmpc.config import IcmpcConfig
from agents.icmpc.costs import PaperCost, ReferenceCost
from agents.icmpc.dynamics import StickRollout, UnicycleRollout
from agents.icmpc.mppi import Mppi
from agents.icmpc.team import TeamRollout
from agents.icmpc.team_cost import TeamCost, TeamWeights

if TYPE_CHECKING:
    from scenes.model import Scene

__all__ = ["Cost", "Model", "build_planner", "team_weights"]

Model = UnicycleRollout | TeamRollout
Cost = ReferenceCost | PaperCost | TeamCost


def build_planner(
    cfg: IcmpcConfig, scene: Scene, rng: np.random.Generator
) -> tuple[Model, Cost, Mppi]:
    """The profile's rollout model, its cost and the MPPI planner over them (one draw from
    `rng` for the initial plan)."""
    bounds = np.array([cfg.v_min, -cfg.omega_max]), np.array([cfg.v_max, cfg.omega_max])
    sigma = np.array([cfg.noise_v, cfg.noise_omega])
    common: dict[str, Any] = {
        "temperature": cfg.temperature,
        "u_min": bounds[0],
        "u_max": bounds[1],
    }
    if cfg.profile == "reference":
        model: Model = UnicycleRollout(cfg.dt)
        ref = ReferenceCost(cfg.w_obs, cfg.w_ent, cfg.w_goal, cfg.clearance)
        mppi = Mppi(
            sigma,
            cfg.samples,
            cfg.horizon,
            rng,
            rollout=model,
            **common,
            running_cost=ref.running,
            terminal_cost=ref.terminal,
            discount=cfg.discount,
        )
        return model, ref, mppi
    cost: PaperCost | TeamCost
    if cfg.profile == "carry":
        model = TeamRollout(
            cfg.dt,
            scene.wrist_xy,
            scene.stick_length,
            scene.wrist_yaw_limits,
            cfg.wheel_separation,
            cfg.wheel_speed_max,
            cfg.wheel_accel,
            cfg.slip_speed,
            with_yaw=False,
        )
        cost = TeamCost(team_weights(cfg), scene_shapes(scene))
        if cfg.side_margin >= 0:
            common.update(classes=cost.sides, switch_margin=cfg.side_margin)
    else:
        model = StickRollout(cfg.dt)
        cost = PaperCost(cfg.w_obs, cfg.w_ent, cfg.w_goal, cfg.clearance, cfg.discount, cfg.w_bound)
    return (
        model,
        cost,
        Mppi(sigma, cfg.samples, cfg.horizon, rng, rollout=model, cost=cost, **common),
    )


def team_weights(cfg: IcmpcConfig) -> TeamWeights:
    """The carry cost's weights and sizes from a config (`agents.icmpc.team_cost`)."""
    return TeamWeights(
        cfg.dt,
        cfg.w_obs,
        cfg.w_ent,
        cfg.w_time,
        cfg.w_goal,
        cfg.w_bound,
        cfg.clearance,
        cfg.hit_gap,
        cfg.c_hit,
        cfg.c_fence,
        cfg.band,
        cfg.goal_margin,
        cfg.discount,
        cfg.base_radius,
        cfg.person_radius,
        cfg.stick_radius,
    )
