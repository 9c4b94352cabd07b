"""Vanilla-MPC: IC-MPC without the entropy term (w_ent = 0), as in the study (method.md §4).

`vanilla` uses the reference profile (the released Vanilla-MPC: base-only rollout, J_obs on
the base, terminal |base_T - g|^2); `vanilla:paper` the paper profile's object-based model and
costs, discount 0.95; `vanilla:carry` the carry profile's rollouts of the team and its costs.
Every other parameter is `IcmpcConfig`'s, overridable with `--set vanilla.KEY=VALUE`. The
belief entries of `Decision.info` are still filled (the HUD shows what IC-MPC would infer),
but they never enter the cost.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from agents.config import ConfigError
from agents.icmpc.controller import IcmpcAgent, IcmpcConfig, build_config, profile_name

__all__ = ["VanillaMpcAgent", "make_vanilla"]


class VanillaMpcAgent(IcmpcAgent):
    """IC-MPC with w_ent = 0.

    Args:
        config: planner parameters; its `w_ent` must be 0 (the default sets it).
        name: the agent's name in recordings.
    """

    def __init__(self, config: IcmpcConfig | None = None, name: str = "vanilla") -> None:
        cfg = config or dataclasses.replace(IcmpcConfig(), w_ent=0.0)
        if cfg.w_ent != 0.0:
            raise ConfigError(
                f"vanilla.w_ent: Vanilla-MPC has no entropy term; expected 0, got {cfg.w_ent}"
            )
        super().__init__(cfg, name)


def make_vanilla(
    variant: str | None, overrides: Mapping[str, Mapping[str, Any]]
) -> VanillaMpcAgent:
    """Registry factory: `vanilla` (reference profile), `vanilla:paper` or `vanilla:carry`;
    `--set vanilla.K=V`."""
    section = {"w_ent": 0.0, **dict(overrides.get("vanilla") or {})}
    cfg = build_config(variant, section, "vanilla")
    return VanillaMpcAgent(cfg, profile_name("vanilla", cfg))
