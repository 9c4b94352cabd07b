"""The IC-MPC planner's parameters: `IcmpcConfig`, its validation and the three profiles.

`IcmpcConfig` holds every parameter of the planner and every cost weight (method.md §4, §5);
its defaults are the reference profile. An invalid value raises `ValueError` naming the field
and what was expected, at construction and on every `dataclasses.replace` (live tuning).

* `profile_config(profile)`: the defaults of "reference" (the released controller), "paper"
  (the paper's controller: discount 0.95, the workspace as a constraint) or "carry" (rollouts
  of the whole team and costs on what can hit something, `CARRY`: its settings for the lab).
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
    "carry_config",
    "profile_config",
]


PROFILES = ("reference", "paper", "carry")
VELOCITY_SOURCES = ("difference", "measured")


_POSITIVE = (
    "dt",
    "temperature",
    "noise_v",
    "noise_omega",
    "clearance",
    "omega_max",
    "band",
    "hit_gap",
    "wheel_separation",
    "wheel_speed_max",
    "wheel_accel",
    "person_lean",
)  # checked > 0
_NON_NEGATIVE = (
    "w_obs",
    "w_ent",
    "w_goal",
    "stop_base_radius",
    "stop_object_radius",
    "w_bound",
    "bound_margin_base",
    "bound_margin_stick",
    "w_time",
    "c_hit",
    "c_fence",
    "goal_margin",
    "base_radius",
    "person_radius",
    "stick_radius",
    "person_tau",
    "person_speed",
    "slip_speed",
)  # checked >= 0


@dataclass(frozen=True)
class IcmpcConfig:
    """Every planner parameter and cost weight. Defaults are the reference profile (§4)."""

    profile: str = "reference"  # "reference" (method.md §4), "paper" (§5) or "carry"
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
    w_bound: float = 100.0  # per m per state beyond the margins (paper); per s at e = 1 (carry)
    bound_margin_base: float = 0.0  # m, the base centre kept this far inside the workspace
    bound_margin_stick: float = 0.05  # m, the stick ends kept this far inside (the geofence's)
    # the carry profile's model and costs (agents.icmpc.team, agents.icmpc.team_cost)
    w_time: float = 1.0  # carry: cost per s before the goal
    c_hit: float = 100.0  # carry: cost of a step with a collision or a stick end outside
    c_fence: float = 10.0  # carry: cost of a step with a point past its geofence margin
    band: float = 0.15  # m, carry: the workspace cost rises over this band inside the margins
    hit_gap: float = 0.02  # m, carry: a smaller gap to an obstacle counts as a collision
    goal_margin: float = 0.03  # m, carry: the stick aims this far inside the goal region
    base_radius: float = 0.24  # m, carry: the base footprint's circumscribed circle
    person_radius: float = 0.2  # m, carry: the person's body about their end of the stick
    stick_radius: float = 0.015  # m, carry: half the stick's thickness
    wheel_separation: float = 0.3153  # m, carry: the Stretch's (agents.diffdrive)
    wheel_speed_max: float = 0.3  # m/s, carry: per wheel
    wheel_accel: float = 0.12  # m/s^2, carry: per-wheel ramp, as the world models it
    slip_speed: float = 0.0  # m/s, carry: a person's pace past the wrist that drags the base
    # (0: the wheels always hold; the world's grip gives 100 N / (70 kg / 0.12 s) = 0.17 m/s)
    person_tau: float = 1.0  # s, carry: the person's velocity turns to their intent (0: held)
    person_speed: float = 0.5  # m/s, carry: the least speed of the person's intent
    person_lean: float = 0.02  # carry: |P(LEFT) - P(RIGHT)| from which the intent is firm
    side_margin: float = -1.0  # cost, carry: a plan keeps its passing sides unless another
    # side's best sample is cheaper by more than this (< 0: every sample averaged, no sides)
    person_window: float = 0.0  # s, carry: span of the person's velocity the rollouts start
    # from (<= velocity_window: the belief's own estimate)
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
        for name in _POSITIVE:
            _check(getattr(self, name) > 0, name, "a positive number", getattr(self, name))
        _check(0 < self.discount <= 1, "discount", "gamma in (0, 1]", self.discount)
        _check(self.v_min <= self.v_max, "v_max", f"a speed >= v_min = {self.v_min}", self.v_max)
        _check(
            self.omega_max * self.dt < math.pi, "omega_max", "omega_max * dt < pi", self.omega_max
        )
        for name in _NON_NEGATIVE:
            _check(getattr(self, name) >= 0, name, "a number >= 0", getattr(self, name))
        for name in ("velocity_window", "person_window"):
            _check(getattr(self, name) >= 0, name, "a duration >= 0 s", getattr(self, name))
        _check(self.show_rollouts >= 0, "show_rollouts", "an integer >= 0", self.show_rollouts)


def _check(ok: bool, name: str, expected: str, got: Any) -> None:
    if not ok:
        raise ValueError(f"{name}: expected {expected}, got {got!r}")


def carry_config() -> IcmpcConfig:
    """The carry profile's settings for the lab (agents/icmpc/team_cost.py names the terms).

    The horizon, 30 steps of 0.25 s = 7.5 s, covers the 2.25 m a base at 0.3 m/s needs to take
    the whole stick past the box from behind it; 1000 samples at the release's noise cover that
    horizon. The weights are per second, so changing dt keeps their meaning: a second of delay
    costs 1 (w_time), a metre still to walk to the goal 3.3 (1 / 0.3 m/s, w_goal), a second at
    half the clearance of 0.2 m from an obstacle 2 (w_obs), a second of one bit of entropy 1
    (w_ent), a second at the geofence margin 20 (w_bound); no discount.

    The update (agents/icmpc/mppi.py) differs from the release's in three settings, measured on
    the calibrated population (24 participants, study seeds 0-3 and 7, the safety layer on):
    * temperature 0.15 (the release's 1): the controls are clipped to [0, 0.3] m/s, so noise of
      0.5 m/s averages back to the middle of the range; at 1 the cost differences between
      samples were too small to pull the plan off it and the robot walked at 0.15 m/s;
    * side_margin 0.25: the update averages only the samples that pass the active obstacle on
      one side, so a plan goes one way round, not between the two, straight at the box; the
      side is the cheapest sample's, or the last plan's while its best sample is within 0.25
      of it (at 0 the side followed an undecided person back and forth, a stalemate of up to
      55 s behind the box; at 0.5 and 1 the robot held its side against the keyboard walker);
    * person_window 1 s: the person's velocity the rollouts start from is taken over the last
      second, so a person who walks in bursts (as on a keyboard) keeps their heading through
      the pauses; with the 0.1 s of the belief's estimate the plan saw them stop every pause.
    The workspace cost rises over a band of 0.05 m inside the geofence's margins (0.15 m by
    default): from the side start the robot, 0.66 m from the edge, then has room to take the
    team round the box on its own side, and does so in 88-100 % of those trials (79-87 % at
    0.15), 0.4 m to the side about 1 s sooner and level with the box 0.4-0.7 s sooner (medians).
    Together: 358 of 360 trials succeed (the reference profile 337; before these, 348; with the
    band at 0.15, 356), the team reaches the goal region at 17.2-18.4 s on average (reference
    22.3-23.0 s), and the released inference's belief drops below 0.1 bit at 9.3-10.2 s against
    9.2-9.4 s (before these, 11.2-11.8 s). Over the trials both profiles finish, it is -0.2 to
    +0.6 s later on average (+0.15 s over the five seeds; the median trial 0.1-0.3 s earlier):
    0.4-2.0 s later from the side start, where the team passes the box closer than the
    reference profile, which swings it wide along the edge (and reaches the goal region 6-8 s
    later), and -1.2 to +0.5 s from behind and in front. People's mean acceleration rises
    from 0.7 to 0.9-1.0 m/s^2. w_ent = 1: at 2 and 3 the keyboard walker collides or is
    overruled (`tests/test_carry.py`).

    K = 1000 and T = 30 stay the default because the plan holds 15 Hz (66.7 ms) at them on a
    2-core laptop-class machine: on a quiet machine `bench/plan.py` times a plan at a median of
    20.7 ms (p90 25-26 ms, 1.65 times the numpy MPPI floor's K = 1000, T = 15 step in the same
    run), and the 24-participant study's trials plan at a median of 19 to 26 ms with the
    study's two workers and other jobs on the machine. On a machine so busy that the floor
    itself takes 35 to 50 ms, a plan takes 55 to 80 ms; `--set icmpc.samples=...` is the
    setting to lower (in simulation a late plan is only recorded, `plan_overrun`).
    """
    return IcmpcConfig(
        profile="carry",
        samples=1000,
        horizon=30,
        dt=0.25,
        discount=1.0,
        w_obs=2.0,
        w_ent=1.0,
        w_goal=3.3,
        w_bound=20.0,
        band=0.05,
        clearance=0.2,
        temperature=0.15,
        side_margin=0.25,
        person_window=1.0,
    )


def profile_config(profile: str | None) -> IcmpcConfig:
    """The defaults of a profile: "reference" (None), "paper" (discount 0.95) or "carry"."""
    name = profile or "reference"
    if name not in PROFILES:
        raise ValueError(f"profile: expected one of {PROFILES}, got {name!r}")
    if name == "paper":
        return IcmpcConfig(profile="paper", discount=0.95)
    if name == "carry":
        return carry_config()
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
            f"unknown robot '{where}:{profile}'; expected {where} (the reference profile), "
            f"{where}:paper or {where}:carry"
        )
    return apply_overrides(profile_config(profile), table, where)
