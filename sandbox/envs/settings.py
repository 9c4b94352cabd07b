"""An environment's `config`: the trial the CLI would run (a `TrialSpec`'s settings and every
`--set` section) plus the environment's own keys (reward weights, observation form, step size).

`parse_config(config, role)` checks everything the CLI checks, the same way (unknown settings
sections and bad values through `agents.registry`, unknown scenes and starts through the scene
reader), and refuses an unknown key with one line naming it, before anything is built or written.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

from agents.config import ConfigError
from agents.registry import SECTIONS, check_sections, check_values
from agents.spec import TrialSpec
from scenes.toml_table import did_you_mean, is_number

__all__ = ["AGENT", "ROLES", "EnvSettings", "RewardConfig", "checked_start", "parse_config"]

ROLES = ("robot", "person", "both")  # who the learner drives: the robot, the person or both
AGENT = "env"  # the spec name of the side the environment's actions drive (in meta.json)
DEFAULT_HUMAN = "population"  # the simulated person of the robot-as-agent environments
DEFAULT_ROBOT = "icmpc"  # the controller of the person-as-agent environments
OBSERVATIONS = ("dict", "box")
# the spec's settings a config may hold (the others, driver/out/name/..., belong to the front end)
SPEC_KEYS = ("scene", "start", "robot", "human", "seed", "max_time", "debug")
ENV_KEYS = ("reward", "observation", "ticks_per_step", "metrics", "belief")


@dataclass(frozen=True, slots=True)
class RewardConfig:
    """The reward's weights (`config["reward"]`); a step's reward is the sum of the terms.

    Attributes:
        progress: per m the stick's centre line came closer to the goal this step.
        goal, collision, dropped, out_of_bounds, timeout: once, on that outcome.
        time: per s of the step (a negative value rewards being quick).
        entropy: per bit of entropy of the robot's belief, per s (negative: reward a belief
            that is clear, IC-MPC's legibility term; needs `belief`).
    """

    progress: float = 1.0  # 1/m
    goal: float = 10.0  # once
    collision: float = -10.0  # once
    dropped: float = -10.0  # once
    out_of_bounds: float = -10.0  # once
    timeout: float = 0.0  # once
    time: float = 0.0  # 1/s
    entropy: float = 0.0  # 1/(bit s)

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not is_number(value):
                raise ConfigError(f"config: reward.{f.name}: expected a number, got {value!r}")

    def outcome(self, kind: str) -> float:
        """The one-off term of an outcome (0 for aborted or error)."""
        return float(getattr(self, kind, 0.0)) if kind in _OUTCOME_TERMS else 0.0


_OUTCOME_TERMS = ("goal", "collision", "dropped", "out_of_bounds", "timeout")


@dataclass(frozen=True)
class EnvSettings:
    """A checked config.

    Attributes:
        role: "robot", "person" or "both" (see `ROLES`).
        spec: the trial; the side the environment drives is named `env`, out is None.
        starts, weights: the start distribution (names and probabilities summing to 1).
        seed: the first episode's seed when `reset()` is given none (None: drawn).
        reward: the weights. observation: "dict" or "box".
        ticks_per_step: ticks per environment step (None: one control period).
        metrics: compute the study's metrics at each episode's end (info["metrics"]).
        belief: where the robot is the learner, infer its belief as IC-MPC does (default: when
            the reward has an entropy term).
    """

    role: str
    spec: TrialSpec
    starts: tuple[str, ...]
    weights: tuple[float, ...]
    seed: int | None
    reward: RewardConfig
    observation: str
    ticks_per_step: int | None
    metrics: bool
    belief: bool


def _starts(value: Any) -> tuple[tuple[str, ...], tuple[float, ...]]:
    """A start name, a list of names (uniform) or {name: weight}."""
    if isinstance(value, str):
        return (value,), (1.0,)
    if isinstance(value, list | tuple) and value and all(isinstance(v, str) for v in value):
        return tuple(value), tuple(1.0 / len(value) for _ in value)
    if isinstance(value, Mapping) and value:
        names = tuple(value)
        w = tuple(value.values())
        if all(isinstance(n, str) for n in names) and all(is_number(x) and x >= 0 for x in w):
            total = float(sum(w))
            if total > 0:
                return names, tuple(float(x) / total for x in w)
    raise ConfigError(
        "config: start: expected a start name, a list of names or {name: weight} with "
        f"weights >= 0, got {value!r}"
    )


def _flag(config: Mapping[str, Any], key: str, default: bool) -> bool:
    value = config.get(key, default)
    if not isinstance(value, bool):
        raise ConfigError(f"config: {key}: expected true or false, got {value!r}")
    return value


def _side(config: Mapping[str, Any], key: str, role: str, default: str) -> str:
    """The spec of the simulated side (`robot` or `human`); the agent's own side is `env`."""
    driven = {"robot": "robot", "person": "human"}.get(role)
    if role == "both" or key == driven:
        if key in config:
            who = "both sides" if role == "both" else f"the {role}"
            raise ConfigError(
                f"config: {key}: the environment's actions drive {who}; "
                f"expected no {key!r} key in this environment"
            )
        return AGENT
    value = config.get(key, default)
    if not isinstance(value, str) or not value.strip():
        raise ConfigError(
            f"config: {key}: expected a {key} spec such as {default!r}, got {value!r}"
        )
    return value.strip()


def parse_config(config: Mapping[str, Any] | None, role: str) -> EnvSettings:
    """Check `config` for an environment of `role` and turn it into `EnvSettings`.

    Raises:
        ConfigError: one line naming the key and what was expected (the CLI's messages for
            the settings sections).
    """
    if role not in ROLES:
        raise ConfigError(f"role: expected one of {', '.join(ROLES)}, got {role!r}")
    config = dict(config or {})
    known = (*SPEC_KEYS, *ENV_KEYS, *sorted(SECTIONS))
    for key in config:
        if key not in known:
            raise ConfigError(
                f"config: {key}: unknown key; expected one of {', '.join(known)}"
                f"{did_you_mean(key, known)}"
            )
    overrides = {k: v for k, v in config.items() if k in SECTIONS}
    for section, table in overrides.items():
        if not isinstance(table, Mapping):
            raise ConfigError(f"config: {section}: expected a table of settings, got {table!r}")
    overrides = {k: dict(v) for k, v in overrides.items()}
    check_sections(overrides, source="config")
    check_values(overrides)
    scene = config.get("scene", "lab")
    if not isinstance(scene, str) or not scene:
        raise ConfigError(f"config: scene: expected a scene name or path, got {scene!r}")
    max_time = config.get("max_time", 60.0)
    if not (is_number(max_time) and max_time > 0):
        raise ConfigError(f"config: max_time: expected a positive number of s, got {max_time!r}")
    seed = config.get("seed")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
        raise ConfigError(f"config: seed: expected a whole number >= 0, got {seed!r}")
    starts, weights = _starts(config.get("start", "side"))
    observation = config.get("observation", "dict")
    if observation not in OBSERVATIONS:
        raise ConfigError(
            f"config: observation: expected one of {', '.join(OBSERVATIONS)}, got "
            f"{observation!r}{did_you_mean(observation, OBSERVATIONS)}"
        )
    reward = config.get("reward") or {}
    if not isinstance(reward, Mapping):
        raise ConfigError(f"config: reward: expected a table of weights, got {reward!r}")
    for key in reward:
        names = [f.name for f in fields(RewardConfig)]
        if key not in names:
            raise ConfigError(
                f"config: reward.{key}: unknown weight; expected one of {', '.join(names)}"
                f"{did_you_mean(key, names)}"
            )
    weights_cfg = RewardConfig(**{k: v for k, v in reward.items() if is_number(v)})
    bad = {k: v for k, v in reward.items() if not is_number(v)}
    if bad:
        key, value = next(iter(bad.items()))
        raise ConfigError(f"config: reward.{key}: expected a number, got {value!r}")
    per = config.get("ticks_per_step")
    if per is not None:
        if isinstance(per, bool) or not isinstance(per, int) or per < 1:
            raise ConfigError(f"config: ticks_per_step: expected a whole number >= 1, got {per!r}")
        if role != "person":
            raise ConfigError(
                "config: ticks_per_step: the robot decides once per control period; only the "
                "person-as-agent environment steps by ticks"
            )
    spec = TrialSpec(
        scene=scene,
        start=starts[0],
        robot=_side(config, "robot", role, DEFAULT_ROBOT),
        human=_side(config, "human", role, DEFAULT_HUMAN),
        seed=0 if seed is None else seed,
        max_time=float(max_time),
        overrides=overrides,
        out=None,
        debug=_flag(config, "debug", False),
    )
    return EnvSettings(
        role=role,
        spec=spec,
        starts=starts,
        weights=weights,
        seed=seed,
        reward=weights_cfg,
        observation=observation,
        ticks_per_step=per,
        metrics=_flag(config, "metrics", True),
        # IC-MPC's inference costs about half a step: on when asked for or rewarded
        belief=_flag(config, "belief", weights_cfg.entropy != 0.0),
    )


def checked_start(scene: Any, starts: tuple[str, ...]) -> None:
    """Refuse a start the scene does not have, with the scene's own message."""
    for name in starts:
        scene.start(name)
