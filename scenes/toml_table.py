"""Typed reading of one TOML table, every problem a `SceneError` naming the file and the key.

`TomlTable` refuses unknown keys up front (with a suggestion for a near miss) and reads
numbers, vectors, strings, flags and nested tables, each with what was expected; `toml_error`
turns a `tomllib` syntax error into the same kind of message.
"""

from __future__ import annotations

import json
import math
import re
import tomllib
from collections.abc import Sequence
from typing import Any

from scenes.model import SceneError, did_you_mean

__all__ = ["MISSING", "TomlTable", "is_number", "toml_error"]

BARE_KEY = re.compile(r"[A-Za-z0-9_-]+\Z")
MISSING: Any = object()  # the default of a required key


def is_number(x: Any) -> bool:
    """A finite int or float (not a bool; not an int too large for a float)."""
    if isinstance(x, bool) or not isinstance(x, int | float):
        return False
    return abs(x) < 1e300 if isinstance(x, int) else math.isfinite(x)


class TomlTable:
    """One TOML table at a key path: refuses unknown keys up front, reads typed values."""

    def __init__(self, source: str, value: Any, path: str, keys: Sequence[str] | None) -> None:
        """`keys=None` accepts any key (a table of named tables, like `[starts]`)."""
        self.source, self.path = source, path
        if not isinstance(value, dict):
            what = (
                "a table of named tables"
                if keys is None
                else f"a table with the keys {', '.join(keys)}"
            )
            raise SceneError(source, path or "(document)", what, value)
        unknown = [k for k in value if k not in keys] if keys is not None else []
        if keys is not None and unknown:
            known, hint = ", ".join(keys), did_you_mean(unknown[0], keys)
            raise self.fail(str(unknown[0]), f"one of the known keys {known}", None, hint)
        self.value: dict[str, Any] = value

    def key(self, name: str) -> str:
        """The key path of `name` in this table, quoted as TOML quotes keys that are not bare."""
        part = name if BARE_KEY.match(name) else json.dumps(name)
        return f"{self.path}.{part}" if self.path else part

    def fail(self, name: str, expected: str, got: Any = None, hint: str = "") -> SceneError:
        return SceneError(self.source, self.key(name), expected, got, hint)

    def get(self, name: str, default: Any, what: str) -> Any:
        if name in self.value:
            return self.value[name]
        if default is MISSING:
            raise self.fail(name, f"{what} (the key is missing)")
        return default

    def number(self, name: str, default: Any = MISSING, *, unit: str, low: str = "") -> float:
        """A finite number; `low` is "" (any), "positive" or "non-negative"."""
        what = f"a {low + ' ' if low else ''}finite number ({unit})"
        v = self.get(name, default, what)
        ok = is_number(v) and (low != "positive" or v > 0) and (low != "non-negative" or v >= 0)
        if not ok:
            raise self.fail(name, what, v)
        return float(v)

    def vector(self, name: str, shape: str, default: Any = MISSING, *, unit: str) -> tuple:
        """A list of numbers; `shape` names them, e.g. "[x, y]" (its comma count gives n)."""
        n = shape.count(",") + 1
        what = f"{shape}, {n} finite numbers ({unit})"
        v = self.get(name, default, what)
        if not (isinstance(v, list | tuple) and len(v) == n and all(is_number(x) for x in v)):
            raise self.fail(name, what, v)
        return tuple(float(x) for x in v)

    def text(self, name: str, default: Any = MISSING) -> str:
        v = self.get(name, default, "a string")
        if not isinstance(v, str):
            raise self.fail(name, "a string", v)
        return v

    def flag(self, name: str, default: Any = MISSING) -> bool:
        v = self.get(name, default, "true or false")
        if not isinstance(v, bool):
            raise self.fail(name, "true or false", v)
        return v

    def table(self, name: str, keys: Sequence[str] | None, default: Any = MISSING) -> TomlTable:
        listed = "named tables" if keys is None else f"the keys {', '.join(keys)}"
        what = f"a [{self.key(name)}] table with {listed}"
        return TomlTable(self.source, self.get(name, default, what), self.key(name), keys)

    def array(self, name: str) -> list[Any]:
        v = self.get(name, [], "")
        if not isinstance(v, list):
            raise self.fail(name, f"an array of tables ([[{self.key(name)}]])", v)
        return v


_TOML_WHERE = re.compile(
    r"^(?P<what>.*?) \((?P<where>at line \d+, column \d+|at end of document)\)$"
)
_TOML_TWICE = re.compile(r"^Cannot declare \((?P<keys>.*)\) twice$")


def toml_error(source: str, exc: tomllib.TOMLDecodeError) -> SceneError:
    """A TOML syntax error of `source` as a SceneError naming the line, or the table declared
    twice."""
    m = _TOML_WHERE.match(str(exc))
    what, where = (m["what"], m["where"]) if m else (str(exc), "")
    twice = _TOML_TWICE.match(what)
    if twice:
        keys = ".".join(k.strip().strip("'\"") for k in twice["keys"].split(",") if k.strip())
        return SceneError(source, keys, f"each table declared once (declared again {where})")
    return SceneError(source, where.removeprefix("at ") or "(document)", f"valid TOML ({what})")
