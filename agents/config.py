"""Frozen config dataclasses and overrides from the command line or a TOML file.

`--set icmpc.samples=1000` becomes `{"icmpc": {"samples": "1000"}}`; `apply_overrides` turns
the strings into the field's type and refuses unknown fields with a message naming the key.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import Any, TypeVar

C = TypeVar("C")


class ConfigError(ValueError):
    """A config value or file that cannot be used; the message names key and expectation."""


def parse_set_options(items: list[str] | None) -> dict[str, dict[str, str]]:
    """Parse `["icmpc.samples=1000", ...]` into `{"icmpc": {"samples": "1000"}}`."""
    out: dict[str, dict[str, str]] = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        section, dot, name = key.strip().partition(".")
        if not sep or not dot or not section or not name:
            raise ConfigError(
                f"--set {item!r}: expected SECTION.KEY=VALUE, e.g. icmpc.samples=1000"
            )
        out.setdefault(section, {})[name] = value.strip()
    return out


def load_config_file(path: str | Path) -> dict[str, dict[str, Any]]:
    """Read a TOML file of `[section]` tables of overrides."""
    p = Path(path)
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"{p}: no such config file") from None
    except IsADirectoryError:
        what = "expected a TOML file of [section] settings, not a folder"
        raise ConfigError(f"{p}: {what}") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{p}: expected a UTF-8 TOML text file") from None
    except OSError as exc:
        raise ConfigError(f"{p}: cannot read the config file ({exc.strerror})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{p}: expected valid TOML ({exc})") from None
    for section, table in data.items():
        if not isinstance(table, dict):
            raise ConfigError(f"{p}: {section}: expected a [{section}] table of settings")
    return data


def merge_overrides(*layers: Mapping[str, Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
    """Later layers win, key by key."""
    out: dict[str, dict[str, Any]] = {}
    for layer in layers:
        for section, table in layer.items():
            out.setdefault(section, {}).update(table)
    return out


def _coerce(value: Any, hint: Any, where: str) -> Any:
    origin = typing.get_origin(hint)
    args = typing.get_args(hint)
    if origin in (typing.Union, getattr(__import__("types"), "UnionType", None)):
        if value in ("none", "None", None) and type(None) in args:
            return None
        inner = [a for a in args if a is not type(None)]
        return _coerce(value, inner[0], where)
    if origin is tuple:
        items = value if isinstance(value, list | tuple) else str(value).strip("()[] ").split(",")
        items = [i for i in items if str(i).strip() != ""]
        elem = args[0] if args else float
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce(i, elem, where) for i in items)
        if len(items) != len(args):
            raise ConfigError(
                f"{where}: expected {len(args)} comma-separated values, got {value!r}"
            )
        return tuple(_coerce(i, a, where) for i, a in zip(items, args, strict=True))
    try:
        if hint is bool:
            if isinstance(value, bool):
                return value
            text = str(value).lower()
            if text in ("1", "true", "yes", "on"):
                return True
            if text in ("0", "false", "no", "off"):
                return False
            raise ValueError
        if hint is int:
            if isinstance(value, float) and not value.is_integer():
                raise ValueError
            return int(value) if not isinstance(value, str) else int(value, 10)
        if hint is float:
            out = float(value)
            if not math.isfinite(out):
                raise ValueError
            return out
        if hint is str:
            return str(value)
    except (TypeError, ValueError):
        kinds = {bool: "true or false", int: "an integer", float: "a finite number"}
        kind = kinds.get(hint, f"a {getattr(hint, '__name__', hint)}")
        raise ConfigError(f"{where}: expected {kind}, got {value!r}") from None
    return value


def apply_overrides(cfg: C, overrides: Mapping[str, Any] | None, section: str) -> C:
    """Return `cfg` with fields replaced from `overrides` (strings or TOML values).

    Raises:
        ConfigError: unknown field (the message lists the known ones) or a value of the wrong type.
    """
    if not overrides:
        return cfg
    assert dataclasses.is_dataclass(cfg) and not isinstance(cfg, type)
    hints = typing.get_type_hints(type(cfg))
    names = [f.name for f in dataclasses.fields(cfg)]
    changes = {}
    for key, value in overrides.items():
        if key not in names:
            raise ConfigError(
                f"{section}.{key}: unknown setting; expected one of {', '.join(names)}"
            )
        changes[key] = _coerce(value, hints[key], f"{section}.{key}")
    try:
        return dataclasses.replace(cfg, **changes)
    except (ValueError, TypeError) as exc:
        raise ConfigError(f"{section}: {exc}") from None


def to_dict(cfg: Any) -> dict[str, Any]:
    """A config dataclass as a JSON-ready dict (tuples become lists)."""
    if dataclasses.is_dataclass(cfg) and not isinstance(cfg, type):
        return dataclasses.asdict(cfg)
    return {}
