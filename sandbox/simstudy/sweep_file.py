"""A sweep file (`main.py sweep --sweep FILE`): the study, its seeds and the grid, in TOML.

    scene = "lab"                      # optional, as `--scene`
    robots = ["icmpc", "vanilla"]      # the conditions
    participants = 24
    seeds = "0-4"                      # or [0, 1, 2, 3, 4]
    human = "population"               # optional
    starts = ["side", "behind"]        # optional: the scene's, in order
    max_time = 60.0                    # s, optional

    [grid]                             # SECTION.KEY = [values]; the cells are every combination
    icmpc.w_ent = [0, 0.5, 1, 2]
    icmpc.clearance = [0.3, 0.5, 0.7]
    population.speed = [[0.5, 0.9], [0.6, 1.1]]   # a range per value

    [settings.icmpc]                   # fixed settings of every cell, as --set
    samples = 200

Options given on the command line win over the file; a `--grid` key replaces the file's list
for that key. Every mistake is one line naming the file and the key.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from sandbox.analysis import StudyError
from sandbox.simstudy.sweep_config import GridAxis, parse_seeds
from scenes.toml_table import MISSING, Table, read_toml

__all__ = ["KEYS", "read_sweep_file"]

KEYS = (
    "scene",
    "robots",
    "participants",
    "seeds",
    "human",
    "starts",
    "max_time",
    "grid",
    "settings",
)


def _grid(t: Table) -> list[GridAxis]:
    grid = t.table("grid", None, {})
    axes = []
    for section, keys in grid.value.items():
        if not isinstance(keys, dict):
            expected = f"a table of KEY = [values] ([grid.{section}] or {section}.KEY = [...])"
            raise grid.fail(section, expected, keys)
        table = grid.table(section, None)
        for name, values in keys.items():
            if not isinstance(values, list) or not values:
                raise table.fail(name, "a non-empty list of values", values)
            axes.append(GridAxis(f"{section}.{name}", tuple(values), f"{t.source}: grid"))
    return axes


def _seeds(t: Table, source: str) -> tuple[int, ...] | None:
    v = t.get("seeds", None, "")
    if v is None:
        return None
    if isinstance(v, str):
        return parse_seeds(v, f"{source}: seeds")
    ok = isinstance(v, list) and v and all(type(x) is int and x >= 0 for x in v)
    if not ok or len(set(v)) != len(v):
        raise t.fail("seeds", 'a list of distinct seeds >= 0, or a string such as "0-4"', v)
    return tuple(v)


def read_sweep_file(path: str | Path) -> dict[str, Any]:
    """The sweep file's fields: those it sets of `KEYS` (`grid` as `GridAxis`es, `settings` as
    `{section: {key: value}}`, `seeds` as a tuple).

    Raises:
        StudyError: the file cannot be read, or a key of the wrong kind, naming it.
    """
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise StudyError.saying(source, "file", "no such sweep file") from None
    except IsADirectoryError:
        raise StudyError.saying(
            source, "file", "expected a TOML sweep file, not a folder"
        ) from None
    except UnicodeDecodeError:
        raise StudyError.saying(source, "file", "expected a UTF-8 TOML text file") from None
    t = Table(source, read_toml(text, source, StudyError), "", KEYS, error=StudyError)
    out: dict[str, Any] = {}
    if "scene" in t.value:
        out["scene"] = t.text("scene", MISSING, "a scene name or .toml path")
    if "human" in t.value:
        out["human"] = t.text("human", MISSING, "a person spec, e.g. population")
    if "robots" in t.value:
        out["robots"] = _names(t, "robots")
    if "starts" in t.value:
        out["starts"] = _names(t, "starts", empty=True)
    if "participants" in t.value:
        out["participants"] = t.integer("participants", low=1)
    if "max_time" in t.value:
        out["max_time"] = t.number("max_time", unit="s", low="positive")
    seeds = _seeds(t, source)
    if seeds is not None:
        out["seeds"] = seeds
    out["grid"] = _grid(t)
    out["settings"] = t.settings("settings")
    return out


def _names(t: Table, key: str, empty: bool = False) -> tuple[str, ...]:
    v = t.get(key, MISSING, "")
    what = f"a {'' if empty else 'non-empty '}list of names (strings)"
    if not isinstance(v, list) or not (v or empty) or not all(isinstance(x, str) for x in v):
        raise t.fail(key, what, v)
    return tuple(v)
