"""Names for robot controllers and people: `--robot icmpc:paper`, `--human committed:left`.

A spec is `NAME` or `NAME:VARIANT`. Each name maps to a factory `"module:function"`, imported
only when used, called as `factory(variant, overrides)` where `overrides` is the dict of
`--set SECTION.KEY=VALUE` settings by section. The laptop side registers its own entries
(keyboard, joystick, teleop pads) with `register_agent` / `register_human`.

`SECTIONS` maps every settings section to its config class. Adding a controller with settings
is one entry in `AGENTS`, one in `SECTIONS` and its config class.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any

from agents.protocols import Agent, HumanInput

Overrides = Mapping[str, Mapping[str, Any]]

AGENTS: dict[str, str] = {
    "stop": "agents.baselines.simple:make_stop",
    "straight": "agents.baselines.simple:make_straight",
    "teleop": "agents.baselines.teleop:make_teleop",
    "icmpc": "agents.icmpc.controller:make_icmpc",
    "vanilla": "agents.baselines.vanilla:make_vanilla",
    "vrnn": "agents.vrnn.agent:make_vrnn",
}
HUMANS: dict[str, str] = {
    "committed": "agents.humans.committed:make_committed",
    "tracked": "agents.stretch.sources:make_tracked",
    "responsive": "agents.humans.responsive:make_responsive",
    "switcher": "agents.humans.switcher:make_switcher",
    "hesitant": "agents.humans.hesitant:make_hesitant",
    "replay": "agents.humans.replay:make_replay",
    "population": "agents.humans.population:make_population",
}


# Every settings section (`--set SECTION.KEY=VALUE`, `[SECTION]` of a --config file) and its
# config class, "module:Class", imported only when checked. Nothing else lists sections: the
# CLI, the study and pilot files and the checks read this table. A controller or a person with
# settings has its section here under its registry name.
SECTIONS: dict[str, str] = {
    # the loop, the simulated world and the robot's hardware
    "world": "sandbox.world_config:WorldConfig",
    "loop": "agents.runner:LoopConfig",
    "safety": "agents.safety:SafetyConfig",
    "stretch": "agents.stretch.driver:StretchConfig",
    "mocap": "agents.stretch.mocap:MocapConfig",
    # controllers
    "icmpc": "agents.icmpc.config:IcmpcConfig",
    "vanilla": "agents.icmpc.config:IcmpcConfig",
    "straight": "agents.baselines.simple:StraightConfig",
    "teleop": "agents.baselines.teleop:TeleopConfig",
    "vrnn": "agents.vrnn.settings:VrnnConfig",
    # simulated people
    "committed": "agents.humans.walking:CommittedConfig",
    "responsive": "agents.humans.responsive:ResponsiveConfig",
    "switcher": "agents.humans.switcher:SwitcherConfig",
    "hesitant": "agents.humans.hesitant:HesitantConfig",
    "population": "agents.humans.population:PopulationConfig",
}


class UnknownNameError(ValueError):
    """A robot or human name that is not registered; the message lists the known names."""


def register_agent(name: str, factory: str) -> None:
    """Register a robot controller factory `"module:function"` under `name`."""
    AGENTS[name] = factory


def register_human(name: str, factory: str) -> None:
    """Register a person factory `"module:function"` under `name`."""
    HUMANS[name] = factory


def split_spec(spec: str) -> tuple[str, str | None]:
    """`"icmpc:paper"` → `("icmpc", "paper")`; `"stop"` → `("stop", None)`."""
    name, sep, variant = spec.partition(":")
    return name.strip(), (variant if sep else None)


def _resolve(table: dict[str, str], spec: str, what: str) -> Callable[..., Any]:
    name, _ = split_spec(spec)
    if name not in table:
        raise UnknownNameError(
            f"unknown {what} {spec!r}; expected one of: {', '.join(sorted(table))}"
        )
    return _load(table[name])


def make_agent(spec: str, overrides: Overrides | None = None) -> Agent:
    """Build the robot controller named by `spec`."""
    factory = _resolve(AGENTS, spec, "robot")
    return factory(split_spec(spec)[1], overrides or {})


def make_human(spec: str, overrides: Overrides | None = None) -> HumanInput:
    """Build the person named by `spec`."""
    factory = _resolve(HUMANS, spec, "human")
    return factory(split_spec(spec)[1], overrides or {})


def _load(target: str) -> Any:
    module, _, name = target.partition(":")
    return getattr(importlib.import_module(module), name)


def section_config(section: str, overrides: Overrides | None = None, base: Any = None) -> Any:
    """The config of settings section `section`: `base` (default: the class's defaults) with
    the section's overrides applied.

    Raises:
        ConfigError: an unknown key or a value of the wrong type, naming `section.key`.
    """
    from agents.config import apply_overrides

    cfg = base if base is not None else _load(SECTIONS[section])()
    return apply_overrides(cfg, (overrides or {}).get(section), section)


def check_sections(overrides: Overrides, source: str = "--set") -> None:
    """Refuse a settings section that nothing reads (`icmpx.samples=1` is a typo, not a no-op).

    Raises:
        ConfigError: naming the section, the known ones and the closest match.
    """
    import difflib

    from agents.config import ConfigError

    known = sorted(SECTIONS)
    for section in overrides:
        if section not in known:
            close = difflib.get_close_matches(section, known, n=1, cutoff=0.6)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise ConfigError(
                f"{source}: {section}: unknown settings section; expected one of "
                f"{', '.join(known)}{hint}"
            )


def check_values(overrides: Overrides) -> None:
    """Build the config of every section the settings name, whether this run uses it or not, so
    that a bad value is an error now instead of going unnoticed (`--set icmpc.samples=abc`
    with `--robot stop`); a config class may add a `validate()` for checks that read files.
    Each section is checked on its own; what sections say to each other (a population
    refusing a trait it draws) is checked where they are used.

    Raises:
        ConfigError: naming the section, the key and what was expected.
    """
    for section in overrides:
        cfg = section_config(section, overrides)
        validate = getattr(cfg, "validate", None)  # checks that read files (a checkpoint)
        if callable(validate):
            validate()
