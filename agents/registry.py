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


# The spellings each name takes, for the lists and the "did you mean" of unknown names: "" is
# the bare name, an upper-case word stands for a value (population:K). Names not listed take no
# variant. A factory that learns a variant adds it here, one word.
VARIANTS: dict[str, tuple[str, ...]] = {
    "icmpc": ("", "paper", "carry"),
    "vanilla": ("", "paper", "carry"),
    "committed": ("left", "right", "random"),
    "switcher": ("", "left", "right", "random"),
    "hesitant": ("", "left", "right", "random", "SPEC"),
    "population": ("", "K"),
    "replay": ("RUN_DIR",),
    "tracked": ("natnet://HOST",),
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
    "gait": "agents.humans.gait:GaitConfig",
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


def known_specs(table: Mapping[str, str]) -> list[str]:
    """Every spelling of the names in `table` (`AGENTS` or `HUMANS`): `icmpc`, `icmpc:paper`,
    ..., in name order."""
    out: list[str] = []
    for name in sorted(table):
        for variant in VARIANTS.get(name, ("",)):
            out.append(f"{name}:{variant}" if variant else name)
    return out


def _hint(spec: str, table: Mapping[str, str]) -> str:
    """` (did you mean 'icmpc'?)` for a spec close to a known spelling (not a placeholder)."""
    from scenes.toml_table import did_you_mean

    choices = [c for c in known_specs(table) if not any(w.isupper() for w in c.split(":")[1:])]
    return did_you_mean(spec, choices)


def _resolve(table: dict[str, str], spec: str, what: str) -> Callable[..., Any]:
    name, _ = split_spec(spec)
    if name not in table:
        raise UnknownNameError(
            f"unknown {what} {spec!r}{_hint(spec, table)}; expected one of: "
            f"{', '.join(known_specs(table))}"
        )
    return _load(table[name])


def check_name(spec: str, what: str = "robot") -> None:
    """Refuse a robot (`what` "robot") or person ("human") name that is not registered, with
    the known spellings and the closest one; the variant is checked when the factory runs.

    Raises:
        UnknownNameError: the name is not registered.
    """
    _resolve(AGENTS if what == "robot" else HUMANS, spec, what)


def _build(table: dict[str, str], spec: str, what: str, overrides: Overrides | None) -> Any:
    factory = _resolve(table, spec, what)
    try:
        return factory(split_spec(spec)[1], overrides or {})
    except UnknownNameError as exc:  # an unknown variant: add the closest spelling
        text = str(exc)
        hint = "" if "did you mean" in text else _hint(spec, table)
        raise UnknownNameError(text + hint) from None


def make_agent(spec: str, overrides: Overrides | None = None) -> Agent:
    """Build the robot controller named by `spec`."""
    return _build(AGENTS, spec, "robot", overrides)  # type: ignore[no-any-return]


def make_human(spec: str, overrides: Overrides | None = None) -> HumanInput:
    """Build the person named by `spec`."""
    return _build(HUMANS, spec, "human", overrides)  # type: ignore[no-any-return]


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
