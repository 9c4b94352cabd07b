"""A TOML table read with its file and key path: every mistake is a `StudyError` of the form
`file: key: expected ..., got ...`, with a suggestion for a near miss; unknown keys are errors."""

from __future__ import annotations

import math
from typing import Any

from agents.config import ConfigError
from agents.registry import split_spec
from scenes.model import did_you_mean

MISSING: Any = object()


class StudyError(ConfigError):
    """A study file that cannot be used: `file: key: expected ...`."""


class Table:
    """One table of a study file at a key path; refuses keys it does not know (`keys=None`
    accepts any key: a table of named tables)."""

    def __init__(self, source: str, value: Any, path: str, keys: tuple[str, ...] | None) -> None:
        self.source, self.path = source, path
        if not isinstance(value, dict):
            raise StudyError(f"{source}: {path or '<top>'}: expected a table, got {value!r}")
        for k in value:
            if keys is not None and k not in keys:
                raise self.fail(
                    k, f"one of the known keys {', '.join(keys)}", None, did_you_mean(k, keys)
                )
        self.value: dict[str, Any] = value

    def key(self, name: str) -> str:
        return f"{self.path}.{name}" if self.path else name

    def fail(self, name: str, expected: str, got: Any = None, hint: str = "") -> StudyError:
        got_text = "" if got is None else f", got {got!r}"
        return StudyError(f"{self.source}: {self.key(name)}: expected {expected}{got_text}{hint}")

    def get(self, name: str, default: Any, what: str) -> Any:
        if name in self.value:
            return self.value[name]
        if default is MISSING:
            raise self.fail(name, f"{what} (the key is missing)")
        return default

    def text(self, name: str, default: Any = MISSING) -> str:
        v = self.get(name, default, "a string")
        if not isinstance(v, str):
            raise self.fail(name, "a string", v)
        return v

    def number(self, name: str, default: float, unit: str) -> float:
        v = self.get(name, default, "a number")
        ok = isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) and v > 0
        if not ok:
            raise self.fail(name, f"a positive number ({unit})", v)
        return float(v)

    def integer(self, name: str, default: int) -> int:
        v = self.get(name, default, "an integer")
        if isinstance(v, bool) or not isinstance(v, int) or v < 0:
            raise self.fail(name, "a non-negative integer", v)
        return v

    def names(
        self, name: str, default: Any, allowed: Any, *, empty: bool = False
    ) -> tuple[str, ...]:
        v = self.get(name, default, "a list of names")
        if not isinstance(v, list) or not (v or empty) or not all(isinstance(x, str) for x in v):
            raise self.fail(name, "a non-empty list of names (strings)", v)
        for x in v:
            if x not in allowed:
                raise self.fail(
                    name,
                    f"names from {', '.join(allowed)}; {x!r} is not one",
                    v,
                    did_you_mean(x, allowed),
                )
        return tuple(v)

    def spec(self, name: str, table: dict[str, str], what: str, default: Any = MISSING) -> str:
        v = self.text(name, default)
        if split_spec(v)[0] not in table:
            known = sorted(table)
            raise self.fail(
                name,
                f"a {what} name, one of {', '.join(known)}",
                v,
                did_you_mean(split_spec(v)[0], known),
            )
        return v

    def table(self, name: str, keys: tuple[str, ...] | None) -> Table:
        return Table(self.source, self.get(name, {}, "a table"), self.key(name), keys)

    def settings(self, name: str) -> dict[str, dict[str, Any]]:
        t = self.table(name, None)
        for section, value in t.value.items():
            if not isinstance(value, dict):
                raise t.fail(section, f"a [{t.key(section)}] table of KEY = VALUE settings", value)
        return {section: dict(value) for section, value in t.value.items()}
