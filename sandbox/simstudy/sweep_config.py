"""What a parameter sweep is: a study, its seeds and a grid of settings; read and checked.

A sweep runs one full simulated study (`sandbox.simstudy.study`: the same counterbalanced
design) for every cell of the grid and every study seed. Within a seed every cell meets the
same participants with the same trial seeds (common random numbers), so cells compare fairly.

A grid axis is a settings key `SECTION.KEY` (any `--set` section of `agents.registry.SECTIONS`)
with a list of values; the cells are every combination (the first axis varies slowest).
Which trials a setting reaches:

* A robot's section (a section named as a robot: `icmpc`, `vanilla`, `straight`, ...) is read
  by that robot alone: `icmpc.w_ent` changes the icmpc condition only, and `vanilla` keeps
  reading its own `vanilla` section. A trial's recording holds only the robot sections of its
  own robot. The trials that the grid leaves unchanged (the vanilla trials of a grid over
  `icmpc.*`) are the same trial in every cell: they run once and every cell shares the
  recording (hard links). A robot section that no robot of the sweep reads is refused.
* `population.*` sets the simulated population's mix (`p_committed`, `p_switcher`) or
  its ranges (`speed = [0.5, 0.9]`) for every condition alike, so the
  conditions meet the same people within a cell; it needs `--human population`.
  `population.seed` is the study seed: sweep it with `--seeds`.
* Every other section (`world`, `loop`, `safety`, the people's) applies to every trial.

Every cell's settings are checked before anything runs: an unknown section or key, a value of
the wrong type, an empty list, a value listed twice, and combinations the config refuses
(`population.p_committed + p_switcher > 1`, `vanilla.w_ent = 1`) are one line naming the key.
"""

from __future__ import annotations

import itertools
import json
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from sandbox.analysis import StudyError
from sandbox.simstudy.study import StudyConfig

__all__ = [
    "Cell",
    "GridAxis",
    "SweepConfig",
    "cells_of",
    "check_sweep",
    "for_robot",
    "grid_from_options",
    "parse_seeds",
    "robot_sections",
]

ROBOT_ONLY = ("stretch", "mocap")  # sections read only on the real robot


@dataclass(frozen=True)
class GridAxis:
    """One axis of the grid: `SECTION.KEY`, its values (TOML values or strings) and where it
    was given (`--grid` or the sweep file; empty: the sweep's source)."""

    key: str
    values: tuple[Any, ...]
    source: str = ""

    @property
    def section(self) -> str:
        """The settings section."""
        return self.key.partition(".")[0]

    @property
    def name(self) -> str:
        """The key within the section."""
        return self.key.partition(".")[2]


@dataclass(frozen=True)
class SweepConfig:
    """A sweep: the study every cell runs, the study seeds and the grid.

    Attributes:
        study: the study (its `seed` is not used: `seeds` are). seeds: study seeds, each a
            replicate of the whole grid. grid: the axes, in cell order (first slowest).
        source: what the grid came from, for messages (`--grid` or the sweep file).
    """

    study: StudyConfig = field(default_factory=StudyConfig)
    seeds: tuple[int, ...] = (0,)
    grid: tuple[GridAxis, ...] = ()
    source: str = "--grid"


@dataclass(frozen=True)
class Cell:
    """One grid point: its index, folder name and settings `{SECTION.KEY: value}`."""

    index: int
    name: str
    settings: dict[str, Any]

    def overrides(self, base: Mapping[str, Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
        """`base` with this cell's settings over it."""
        out = {s: dict(t) for s, t in base.items()}
        for key, value in self.settings.items():
            section, _, name = key.partition(".")
            out.setdefault(section, {})[name] = value
        return out


def parse_seeds(text: str, source: str = "--seeds") -> tuple[int, ...]:
    """`0-4`, `0,1,2` or `0-4,10` as study seeds, each once, in the order given."""
    out: list[int] = []
    for part in (p.strip() for p in str(text).split(",")):
        m = re.fullmatch(r"(\d+)(?:-(\d+))?", part)
        if not m or (m[2] is not None and int(m[2]) < int(m[1])):
            raise StudyError(source, "seeds", "seeds >= 0 as 0-4, 0,1,2 or 0-4,10", text)
        out += range(int(m[1]), int(m[2] or m[1]) + 1)
    if len(set(out)) != len(out):
        raise StudyError(source, "seeds", "each seed once", text)
    return tuple(out)


def grid_from_options(options: Sequence[str]) -> list[GridAxis]:
    """`--grid SECTION.KEY=V1,V2,...` options as axes (values as strings). Values that are
    themselves lists (`population.speed`) are separated by `;`: `0.5,0.9;0.6,1.0`."""
    axes = []
    for item in options:
        key, sep, values = item.partition("=")
        key = key.strip()
        if not sep or not re.fullmatch(r"[A-Za-z_]\w*\.[A-Za-z_]\w*", key):
            raise StudyError(
                "--grid", item, "SECTION.KEY=V1,V2,..., e.g. icmpc.w_ent=0,0.5,1", None
            )
        parts = values.split(";") if ";" in values else values.split(",")
        axes.append(GridAxis(key, tuple(p.strip() for p in parts if p.strip()), "--grid"))
    return axes


def robot_sections() -> set[str]:
    """The settings sections that belong to one robot controller (read by it alone)."""
    from agents.registry import AGENTS, SECTIONS

    return {name for name in AGENTS if name in SECTIONS}


def for_robot(robot: str, overrides: Mapping[str, Mapping[str, Any]]) -> dict[str, dict]:
    """The settings a trial of `robot` reads: every section but the other robots' own."""
    from agents.registry import split_spec

    own = split_spec(robot)[0]
    mine = robot_sections() - {own}
    return {s: dict(t) for s, t in overrides.items() if s not in mine}


def _cell_name(index: int, width: int, settings: Mapping[str, Any]) -> str:
    from agents.recording import slug

    names = [k.partition(".")[2] for k in settings]
    parts = []
    for key, value in settings.items():
        name = key.partition(".")[2] if names.count(key.partition(".")[2]) == 1 else key
        text = ",".join(map(str, value)) if isinstance(value, list | tuple) else str(value)
        parts.append(f"{name}-{text}")
    return slug("_".join([f"c{index:0{width}d}", *parts]))


def cells_of(cfg: SweepConfig) -> list[Cell]:
    """Every combination of the grid's values, the first axis varying slowest."""
    combos = list(itertools.product(*(axis.values for axis in cfg.grid)))
    width = max(2, len(str(len(combos) - 1)))
    cells = []
    for i, combo in enumerate(combos):
        settings = {axis.key: v for axis, v in zip(cfg.grid, combo, strict=True)}
        cells.append(Cell(i, _cell_name(i, width, settings), settings))
    return cells


def _plain(value: Any) -> Any:
    return list(value) if isinstance(value, tuple) else value


def _check_axis(cfg: SweepConfig, axis: GridAxis, seen: set[str]) -> None:
    """The axis names a section and key the sweep reads, with a non-empty list of values."""
    from agents.registry import SECTIONS, split_spec
    from scenes.toml_table import did_you_mean

    src, key = axis.source or cfg.source, axis.key
    if key in seen:
        raise StudyError.saying(src, key, "gridded twice; give each key one list of values")
    seen.add(key)
    if axis.section not in SECTIONS:
        hint = did_you_mean(axis.section, SECTIONS)
        expected = f"a settings section, one of {', '.join(sorted(SECTIONS))}"
        raise StudyError(src, key, expected, axis.section, hint)
    robots = {split_spec(r)[0] for r in cfg.study.robots}
    if axis.section in robot_sections() and axis.section not in robots:
        raise StudyError.saying(
            src,
            key,
            f"no condition reads the {axis.section} section (robots: "
            f"{', '.join(cfg.study.robots)}); grid a section of a robot of the sweep",
        )
    if axis.section in ROBOT_ONLY:
        raise StudyError.saying(src, key, "read only on the real robot, not in simulation")
    if axis.section == "population" and cfg.study.trial.human != "population":
        raise StudyError.saying(src, key, "the population's settings need --human population")
    if key == "population.seed":
        raise StudyError.saying(src, key, "the population's seed is the study seed: use --seeds")
    if not axis.values:
        raise StudyError(src, key, "a non-empty list of values", list(axis.values))
    texts = [json.dumps(_plain(v)) for v in axis.values]
    for v, t in zip(axis.values, texts, strict=True):
        if texts.count(t) > 1:
            raise StudyError(src, key, "each value once", list(axis.values), f" ({v!r} twice)")


def _typed(cfg: SweepConfig, cells: list[Cell]) -> SweepConfig:
    """Check every cell's settings (each section built as a trial builds it) and return the
    sweep with each grid value as the config reads it (`"0.5"` -> 0.5, `[0.5, 0.9]` -> list)."""
    from agents.config import ConfigError
    from agents.registry import section_config

    base = cfg.study.trial.overrides
    typed: dict[str, dict[str, Any]] = {a.key: {} for a in cfg.grid}
    for cell in cells:
        overrides = cell.overrides(base)
        for axis in cfg.grid:
            raw = cell.settings[axis.key]
            try:
                value = getattr(section_config(axis.section, overrides), axis.name)
            except ConfigError as exc:
                raise StudyError.saying(cfg.source, _where(cell), str(exc)) from None
            typed[axis.key][json.dumps(_plain(raw))] = _plain(value)
    grid = tuple(
        GridAxis(a.key, tuple(typed[a.key][json.dumps(_plain(v))] for v in a.values), a.source)
        for a in cfg.grid
    )
    return SweepConfig(cfg.study, cfg.seeds, grid, cfg.source)


def _where(cell: Cell) -> str:
    settings = ", ".join(f"{k}={_plain(v)}" for k, v in cell.settings.items())
    return f"cell {cell.name} ({settings})" if settings else f"cell {cell.name}"


def check_sweep(cfg: SweepConfig) -> SweepConfig:
    """Refuse a grid that cannot run, before anything runs; the sweep with typed values.

    Checks each axis, every cell's settings, and builds each robot and the first participant
    with every distinct setting they read (a robot that refuses a value, `vanilla.w_ent = 1`;
    a population that refuses a trait it draws), so no cell fails once the sweep has started.

    Raises:
        StudyError: naming the source (`--grid` or the sweep file), the key or the cell.
    """
    if not cfg.seeds:
        raise StudyError(cfg.source, "seeds", "at least one study seed", [])
    seen: set[str] = set()
    for axis in cfg.grid:
        _check_axis(cfg, axis, seen)
    cfg = _typed(cfg, cells_of(cfg))
    _check_builds(cfg)
    return cfg


def _check_builds(cfg: SweepConfig) -> None:
    from agents.config import ConfigError
    from agents.registry import make_agent, make_human
    from sandbox.simstudy.study import human_for

    built: set[str] = set()
    human = human_for(cfg.study, 0)
    for cell in cells_of(cfg):
        overrides = cell.overrides(cfg.study.trial.overrides)
        for robot in cfg.study.robots:
            reads = for_robot(robot, overrides)
            token = json.dumps([robot, reads], sort_keys=True, default=str)
            if token in built:
                continue
            built.add(token)
            try:
                make_agent(robot, reads)
                make_human(human, reads)
            except (ConfigError, ValueError) as exc:
                raise StudyError.saying(cfg.source, _where(cell), str(exc)) from None
