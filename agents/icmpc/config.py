"""The IC-MPC planner's parameters: `IcmpcConfig`, its validation and the two profiles.

`IcmpcConfig` holds every parameter of the planner and every cost weight (method.md §4, §5);
its defaults are the reference profile. An invalid value raises `ValueError` naming the field
and what was expected, at construction and on every `dataclasses.replace` (live tuning).

* `profile_config(profile)`: the defaults of "reference" (the released controller) or
  "paper" (the paper's controller: discount 0.95).
* `build_config(variant, section, where)`: the config a registry factory builds, from the
  variant of a robot spec (`icmpc:paper`) and its `--set where.KEY=VALUE` overrides.

`agents.icmpc.controller` re-exports these names.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from agents.config import apply_overrides
from agents.registry import UnknownNameError

__all__ = [
    "PROFILES",
    "VELOCITY_SOURCES",
    "IcmpcConfig",
    "build_config",
    "profile_config",
]


PROFILES = ("reference", "paper")
VELOCITY_SOURCES = ("difference", "measured")


@dataclass(frozen=True)
class IcmpcConfig:
    """Every planner parameter and cost weight. Defaults are the reference profile (§4)."""

    profile: str = "reference"  # "reference" (method.md §4) or "paper" (§5)
    samples: int = 100  # K, sampled control sequences per plan
    horizon: int = 15  # T, steps per rollout
    dt: float = 0.25  # s, rollout step
    temperature: float = 1.0  # lambda, cost units
    noise_v: float = 0.25  # Sigma_vv, (m/s)^2
    noise_omega: float = 1.0  # Sigma_ww, (rad/s)^2
    v_min: float = 0.0  # m/s (the robot never reverses)
    v_max: float = 0.3  # m/s
    omega_max: float = 1.0  # rad/s, omega in [-omega_max, omega_max]
    discount: float = 1.0  # gamma on the running cost, per step (paper: 0.95)
    w_obs: float = 1.0  # weight of J_obs, cost per step
    w_ent: float = 1.0  # weight of the entropy, cost per bit per step (Vanilla-MPC: 0)
    w_goal: float = 1.0  # weight of the terminal cost, cost per m^2
    clearance: float = 0.5  # delta, m: J_obs = max(0, -log2(d / delta))
    stop_base_radius: float = 0.1  # m, stop when the base is this close to the goal
    stop_object_radius: float = 0.25  # m, or when the stick centre is this close
    velocity_window: float = 0.1  # s, finite-difference span of the person's velocity
    human_velocity: str = "difference"  # "difference" (the study) or "measured" (obs field)
    show_rollouts: int = 30  # sampled rollouts copied into Decision.info

    def __post_init__(self) -> None:
        _check(self.profile in PROFILES, "profile", f"one of {PROFILES}", self.profile)
        _check(
            self.human_velocity in VELOCITY_SOURCES,
            "human_velocity",
            f"one of {VELOCITY_SOURCES}",
            self.human_velocity,
        )
        for name in ("samples", "horizon"):
            _check(getattr(self, name) >= 1, name, "an integer >= 1", getattr(self, name))
        for name in ("dt", "temperature", "noise_v", "noise_omega", "clearance", "omega_max"):
            _check(getattr(self, name) > 0, name, "a positive number", getattr(self, name))
        _check(0 < self.discount <= 1, "discount", "gamma in (0, 1]", self.discount)
        _check(self.v_min <= self.v_max, "v_max", f"a speed >= v_min = {self.v_min}", self.v_max)
        _check(
            self.omega_max * self.dt < math.pi, "omega_max", "omega_max * dt < pi", self.omega_max
        )
        for name in ("w_obs", "w_ent", "w_goal", "stop_base_radius", "stop_object_radius"):
            _check(getattr(self, name) >= 0, name, "a number >= 0", getattr(self, name))
        _check(
            self.velocity_window >= 0, "velocity_window", "a duration >= 0 s", self.velocity_window
        )
        _check(self.show_rollouts >= 0, "show_rollouts", "an integer >= 0", self.show_rollouts)


def _check(ok: bool, name: str, expected: str, got: Any) -> None:
    if not ok:
        raise ValueError(f"{name}: expected {expected}, got {got!r}")


def profile_config(profile: str | None) -> IcmpcConfig:
    """The defaults of a profile: "reference" (None) or "paper" (discount 0.95)."""
    name = profile or "reference"
    if name not in PROFILES:
        raise ValueError(f"profile: expected one of {PROFILES}, got {name!r}")
    if name == "paper":
        return IcmpcConfig(profile="paper", discount=0.95)
    return IcmpcConfig()


def build_config(variant: str | None, section: Mapping[str, Any] | None, where: str) -> IcmpcConfig:
    """The profile named by `variant` (or by a `profile` override), then the overrides.

    Raises:
        UnknownNameError: an unknown variant. ConfigError: a bad override.
    """
    table = dict(section or {})
    profile = str(table.pop("profile", None) or variant or "reference")
    if profile not in PROFILES:
        raise UnknownNameError(
            f"unknown robot '{where}:{profile}'; expected {where} (the reference profile) "
            f"or {where}:paper"
        )
    return apply_overrides(profile_config(profile), table, where)
