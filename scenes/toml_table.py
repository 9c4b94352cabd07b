"""Typed reading of one table of a settings file, every problem one line naming the file and key.

The one reader of scene files, study files and session files (TOML or JSON, parsed into nested
dicts). `Table` refuses unknown keys up front (with a suggestion for a near miss) and reads
numbers, whole numbers, vectors, strings, flags, name lists, arrays and nested tables, each with
what was expected. Every mistake is a `TableError` (or the subclass a reader asks for, e.g.
`SceneError`, `StudyError`) of one form:

    FILE: KEY.PATH: expected WHAT, got VALUE (did you mean 'NAME'?)

`toml_error` turns a `tomllib` syntax error into the same kind of message.

A reader that reports every mistake of a file at once gives its tables a `problems` list:
unknown keys are then added to it (all of them) instead of raised, and the reader catches each
value's error with `Problems.attempt`; `TableError.combined` makes one error whose message
lists them, one per line (`problems` holds them one by one).
"""

from __future__ import annotations

import difflib
import json
import math
import re
import tomllib
from collections.abc import Callable, Sequence
from typing import Any, TypeVar

T = TypeVar("T")

__all__ = [
    "MISSING",
    "Problems",
    "Table",
    "TableError",
    "did_you_mean",
    "is_number",
    "read_toml",
    "toml_error",
]

BARE_KEY = re.compile(r"[A-Za-z0-9_-]+\Z")
MISSING: Any = object()  # the default of a required key


class TableError(ValueError):
    """A file that cannot be used: `source: key: expected ..., got ...`.

    Attributes:
        source: the file (or what the values came from when there is no file).
        key: the key path inside it, e.g. `obstacles[0].size` or `starts.side.robot`.
    """

    def __init__(
        self, source: str, key: str, expected: str, got: Any = None, hint: str = ""
    ) -> None:
        got_text = "" if got is None else f", got {short_repr(got)}"
        super().__init__(f"{source}: {key}: expected {expected}{got_text}{hint}")
        self.source, self.key = source, key
        self.problems: list[TableError] = [self]

    @classmethod
    def saying(cls, source: str, key: str, detail: str) -> TableError:
        """`source: key: detail`, for a problem that is not a value of the wrong kind."""
        err = cls.__new__(cls)
        ValueError.__init__(err, f"{source}: {key}: {detail}")
        err.source, err.key, err.problems = source, key, [err]
        return err

    @classmethod
    def combined(cls, errors: Sequence[TableError]) -> TableError:
        """One error for several problems of a file: its message lists them, one per line, in
        the order found; `problems` holds them (a single problem is returned as it is)."""
        if len(errors) == 1:
            return errors[0]
        err = cls.__new__(cls)
        ValueError.__init__(err, "\n".join(str(e) for e in errors))
        err.source, err.key, err.problems = errors[0].source, errors[0].key, list(errors)
        return err

    def __str__(self) -> str:
        return str(self.args[0])


def short_repr(value: Any, limit: int = 80) -> str:
    """`repr(value)`, cut to `limit` characters."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def did_you_mean(word: str, choices: Any) -> str:
    """` (did you mean 'side'?)` when `word` is close to one of `choices`, else ``."""
    close = difflib.get_close_matches(str(word), [str(c) for c in choices], n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def is_number(x: Any) -> bool:
    """A finite int or float (not a bool; not an int too large for a float)."""
    if isinstance(x, bool) or not isinstance(x, int | float):
        return False
    return abs(x) < 1e300 if isinstance(x, int) else math.isfinite(x)


_LOW = {"": "", "positive": "positive ", "non-negative": "non-negative "}


class Table:
    """One table at a key path: refuses unknown keys up front, reads typed values.

    Args:
        source: the file, for messages. value: the parsed table. path: its key path ("" top).
        keys: the keys it may hold; None accepts any key (a table of named tables).
        error: the error class raised (a `TableError` subclass); nested tables inherit it.
        what: what the document is called when it is not a table (e.g. "a JSON object").
    """

    def __init__(
        self,
        source: str,
        value: Any,
        path: str,
        keys: Sequence[str] | None,
        *,
        error: type[TableError] = TableError,
        what: str = "",
        problems: list[TableError] | None = None,
    ) -> None:
        self.source, self.path, self.error, self.problems = source, path, error, problems
        if not isinstance(value, dict):
            listed = "named tables" if keys is None else f"the keys {', '.join(keys)}"
            raise error(source, path or "(document)", what or f"a table with {listed}", value)
        unknown = [k for k in value if k not in keys] if keys is not None else []
        if keys is not None and unknown:
            known = ", ".join(keys)
            errors = [
                self.fail(str(k), f"one of the known keys {known}", None, did_you_mean(k, keys))
                for k in unknown
            ]
            if problems is None:
                raise errors[0]
            problems.extend(errors)  # and read the known keys on
            value = {k: v for k, v in value.items() if k in keys}
        self.value: dict[str, Any] = value

    def key(self, name: str) -> str:
        """The key path of `name` in this table, quoted as TOML quotes keys that are not bare."""
        part = name if BARE_KEY.match(name) else json.dumps(name)
        return f"{self.path}.{part}" if self.path else part

    def fail(self, name: str, expected: str, got: Any = None, hint: str = "") -> TableError:
        """The error for key `name` of this table (to raise)."""
        return self.error(self.source, self.key(name), expected, got, hint)

    def get(self, name: str, default: Any, what: str) -> Any:
        """The raw value of `name`; `default` when absent (MISSING: the key is required)."""
        if name in self.value:
            return self.value[name]
        if default is MISSING:
            raise self.fail(name, f"{what} (the key is missing)")
        return default

    def number(self, name: str, default: Any = MISSING, *, unit: str, low: str = "") -> float:
        """A finite number; `low` is "" (any), "positive" or "non-negative"."""
        what = f"a {_LOW[low]}finite number ({unit})"
        v = self.get(name, default, what)
        ok = is_number(v) and (low != "positive" or v > 0) and (low != "non-negative" or v >= 0)
        if not ok:
            raise self.fail(name, what, v)
        return float(v)

    def integer(self, name: str, default: Any = MISSING, *, low: int = 0) -> int:
        """A whole number >= `low` (not a bool, not a float)."""
        what = "a non-negative integer" if low == 0 else f"an integer >= {low}"
        v = self.get(name, default, what)
        if isinstance(v, bool) or not isinstance(v, int) or v < low:
            raise self.fail(name, what, v)
        return v

    def vector(self, name: str, shape: str, default: Any = MISSING, *, unit: str) -> tuple:
        """A list of numbers; `shape` names them, e.g. "[x, y]" (its comma count gives n)."""
        n = shape.count(",") + 1
        what = f"{shape}, {n} finite numbers ({unit})"
        v = self.get(name, default, what)
        if not (isinstance(v, list | tuple) and len(v) == n and all(is_number(x) for x in v)):
            raise self.fail(name, what, v)
        return tuple(float(x) for x in v)

    def text(self, name: str, default: Any = MISSING, what: str = "a string") -> str:
        """A string; `what` says what it is for ("the participant ID")."""
        v = self.get(name, default, what)
        if not isinstance(v, str):
            raise self.fail(name, what, v)
        return v

    def choice(self, name: str, choices: Sequence[str], default: Any = MISSING) -> str:
        """One of `choices`."""
        v = self.text(name, default, f"one of {', '.join(choices)}")
        if v not in choices:
            raise self.fail(name, f"one of {', '.join(choices)}", v, did_you_mean(v, choices))
        return v

    def flag(self, name: str, default: Any = MISSING) -> bool:
        """true or false."""
        v = self.get(name, default, "true or false")
        if not isinstance(v, bool):
            raise self.fail(name, "true or false", v)
        return v

    def names(
        self, name: str, default: Any, allowed: Sequence[str], *, empty: bool = False
    ) -> tuple[str, ...]:
        """A list of names, each one of `allowed`; empty only when `empty`."""
        what = f"a {'' if empty else 'non-empty '}list of names (strings)"
        v = self.get(name, default, what)
        if not isinstance(v, list) or not (v or empty) or not all(isinstance(x, str) for x in v):
            raise self.fail(name, what, v)
        for x in v:
            if x not in allowed:
                expected = f"names from {', '.join(allowed)}; {x!r} is not one"
                raise self.fail(name, expected, v, did_you_mean(x, allowed))
        return tuple(v)

    def table(
        self, name: str, keys: Sequence[str] | None, default: Any = MISSING, what: str = ""
    ) -> Table:
        """The nested table `name` (`keys` as for `Table`)."""
        listed = "named tables" if keys is None else f"the keys {', '.join(keys)}"
        value = self.get(name, default, what or f"a [{self.key(name)}] table with {listed}")
        return Table(
            self.source,
            value,
            self.key(name),
            keys,
            error=self.error,
            what=what,
            problems=self.problems,
        )

    def array(self, name: str, default: Any = (), what: str = "") -> list[Any]:
        """A list (of tables: `[[name]]`)."""
        what = what or f"an array of tables ([[{self.key(name)}]])"
        v = self.get(name, list(default) if default is not MISSING else MISSING, what)
        if not isinstance(v, list):
            raise self.fail(name, what, v)
        return v

    def settings(self, name: str) -> dict[str, dict[str, Any]]:
        """`[name.SECTION]` tables of KEY = VALUE settings, as `--set SECTION.KEY=VALUE`."""
        t = self.table(name, None, {})
        for section, value in t.value.items():
            if not isinstance(value, dict):
                raise t.fail(section, f"a [{t.key(section)}] table of KEY = VALUE settings", value)
        return {section: dict(value) for section, value in t.value.items()}


class Problems:
    """The mistakes of one file so far, for a reader that reports them all at once."""

    def __init__(self) -> None:
        self.errors: list[TableError] = []

    def attempt(self, read: Callable[[], T], fallback: T) -> T:
        """`read()`, or `fallback` when it raises a `TableError` (kept, with all it holds)."""
        try:
            return read()
        except TableError as exc:
            self.errors.extend(exc.problems)
            return fallback

    def raise_any(self, error: type[TableError] = TableError) -> None:
        """Raise the mistakes found, as one `error` listing them (`TableError.combined`)."""
        if self.errors:
            found = self.errors
            raise (error.combined(found) if len(found) > 1 else found[0])


_TOML_WHERE = re.compile(
    r"^(?P<what>.*?) \((?P<where>at line \d+, column \d+|at end of document)\)$"
)
_TOML_TWICE = re.compile(r"^Cannot declare \((?P<keys>.*)\) twice$")


def toml_error(
    source: str, exc: tomllib.TOMLDecodeError, error: type[TableError] = TableError
) -> TableError:
    """A TOML syntax error of `source` as an error naming the line, or the table declared
    twice."""
    m = _TOML_WHERE.match(str(exc))
    what, where = (m["what"], m["where"]) if m else (str(exc), "")
    twice = _TOML_TWICE.match(what)
    if twice:
        keys = ".".join(k.strip().strip("'\"") for k in twice["keys"].split(",") if k.strip())
        return error(source, keys, f"each table declared once (declared again {where})")
    return error(source, where.removeprefix("at ") or "(document)", f"valid TOML ({what})")


def read_toml(text: str, source: str, error: type[TableError] = TableError) -> dict[str, Any]:
    """Parse TOML text; a syntax error is one `error` naming the line."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise toml_error(source, exc, error) from None
