"""Run directories: `RunRecorder` writes `meta.json` + `ticks.jsonl`; `load_recording()` reads them.

A run directory holds:
  meta.json    scene, every resolved config, seed, names, versions; on close also the outcome
  ticks.jsonl  one JSON object per tick:
      i, t            tick index and time (s)
      obs             the observation, in `meta["columns"]["obs"]` order (SI, map frame)
      u, h            robot command (v m/s, omega rad/s) and person command (vx, vy m/s)
      d               1 when the agent planned at this tick
      truth           ground truth from the driver, name -> number or list
      agent           small entries of the decision info (only on planning ticks)
      ev              events [[t, kind, cause], ...] (only when there are any)
      outcome         [kind, cause, t] on the final tick

Entries of the decision info named in its `debug_keys` entry (rollouts and the like) are kept
only by a `debug` recorder. Commands are written at full precision (a replay must reproduce
them exactly); observations, truth and agent info are rounded to 1e-6 of their unit to keep
files small. The file is flushed at least once a second of wall time and closed on every
ending.

Reading lives in `agents.recording_reader`; its names (`load_recording`, `Recording`,
`RecordingError`, `read_meta`, `read_tick_rows`, `TICK_KEYS`) are importable from here too.
"""

from __future__ import annotations

import json
import math
import os
import platform
import re
import time
from collections.abc import Mapping
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from agents.recording_reader import (
    TICK_KEYS,
    Recording,
    RecordingError,
    load_recording,
    read_meta,
    read_tick_rows,
)
from agents.types import OBSERVATION_COLUMNS, Outcome, Tick

__all__ = [
    "DIGITS",
    "FORMAT_VERSION",
    "SMALL",
    "TICK_KEYS",
    "Recording",
    "RecordingError",
    "RunRecorder",
    "load_recording",
    "read_meta",
    "read_tick_rows",
    "slug",
    "versions",
]

FORMAT_VERSION = 1
DIGITS = 6
SMALL = 32  # entries of Decision.info with at most this many numbers are recorded by default


def _r(x: float) -> float | None:
    return round(x, DIGITS) if math.isfinite(x) else None


def _compact(value: Any, debug: bool) -> Any:
    """A JSON-ready, rounded copy of an info/truth value, or `...` to skip it."""
    if isinstance(value, bool | str) or value is None:
        return value
    if isinstance(value, int):
        return value
    if isinstance(value, float):
        return _r(value)
    if isinstance(value, tuple | list) and all(isinstance(v, float | int) for v in value):
        if len(value) > SMALL and not debug:
            return ...
        return [_r(float(v)) for v in value]
    if isinstance(value, np.ndarray | np.generic):
        arr = np.asarray(value)
        if arr.dtype.kind in "biuf" and (arr.size <= SMALL or debug):
            rounded = np.round(arr.astype(float), DIGITS)
            return np.where(np.isfinite(rounded), rounded, np.nan).tolist()
        return ...
    return ...


def _piece(key: str, n: int) -> str:
    """The %-template of one truth entry: a float (n = -1) or a list of n numbers."""
    if not isinstance(key, str):
        raise TypeError(key)
    name = json.dumps(key).replace("%", "%%")
    return f"{name}:%.6f" if n < 0 else f"{name}:[{','.join(['%.6f'] * n)}]"


def _head(n_obs: int) -> str:
    """The %-template of a line up to its truth entries."""
    obs = ",".join(["%.6f"] * n_obs)
    return '{"i":%d,"t":%r,"obs":[' + obs + '],"u":[%r,%r],"h":[%r,%r],"d":%d,"truth":{'


def slug(text: str) -> str:
    """A file-name-safe version of a name (`committed:left` → `committed-left`)."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "-", text).strip("-") or "x"


def versions() -> dict[str, str]:
    """Versions of the interpreter and the numeric libraries, for meta.json."""
    out = {"python": platform.python_version(), "numpy": np.__version__}
    try:
        from importlib.metadata import version

        out["cotransport"] = version("cotransport")
    except Exception:  # not installed: running from a checkout
        out["cotransport"] = "checkout"
    return out


class RunRecorder:
    """Writes one trial into `root/NAME` (a new directory; never overwrites an existing one)."""

    def __init__(self, root: str | Path, name: str, *, debug: bool = False) -> None:
        self.root, self.name, self.debug = Path(root), slug(name), debug
        self.path: Path | None = None
        self._fh: Any = None
        self._meta: dict[str, Any] = {}
        self._last_flush = 0.0
        self._plans: dict[tuple[str, ...], tuple[str, int, frozenset[str]] | None] = {}

    def open(self, meta: dict[str, Any]) -> None:
        """Create the run directory and write `meta.json`."""
        self.root.mkdir(parents=True, exist_ok=True)
        base = self.root / self.name
        path, n = base, 1
        while True:
            try:
                path.mkdir()
                break
            except FileExistsError:
                n += 1
                path = base.with_name(f"{base.name}_{n}")
        self.path = path
        self._meta = {
            "format": FORMAT_VERSION,
            "created": datetime.now(UTC).isoformat(),
            "versions": versions(),
            "columns": {"obs": list(OBSERVATION_COLUMNS)},
            **meta,
        }
        self._write_meta()
        self._fh = open(path / "ticks.jsonl", "w", encoding="utf-8")  # noqa: SIM115
        self._last_flush = time.monotonic()

    def _write_meta(self) -> None:
        assert self.path is not None
        tmp = self.path / "meta.json.tmp"
        tmp.write_text(
            json.dumps(self._meta, indent=1, default=json_default) + "\n", encoding="utf-8"
        )
        os.replace(tmp, self.path / "meta.json")

    def write(self, tick: Tick) -> None:
        """Append one tick; flush when a second of wall time has passed."""
        if self._fh is None:
            return
        line = self._fast_line(tick)
        if line is None:
            line = json.dumps(self._row(tick), separators=(",", ":"))
        # one write per line: an interrupt between two writes would glue the next line onto it
        self._fh.write(line + "\n")
        now = time.monotonic()
        if now - self._last_flush >= 1.0:
            self._fh.flush()
            self._last_flush = now

    def _row(self, tick: Tick) -> dict[str, Any]:
        """The tick as the JSON object of one line (the general path)."""
        row: dict[str, Any] = {
            "i": tick.i,
            "t": round(tick.t, 9),
            "obs": [_r(x) for x in tick.obs.as_row()],
            "u": [tick.robot_cmd.v, tick.robot_cmd.omega],
            "h": [tick.human_cmd.vx, tick.human_cmd.vy],
            "d": int(tick.decided),
            "truth": self._small(tick.truth),
        }
        row.update(self._tail(tick))
        return row

    def _tail(self, tick: Tick) -> dict[str, Any]:
        row: dict[str, Any] = {}
        if tick.decided:
            row["agent"] = self._small(tick.info)
        if tick.events:
            row["ev"] = [[round(e.t, 9), e.kind, e.cause] for e in tick.events]
        if tick.outcome is not None:
            row["outcome"] = [tick.outcome.kind, tick.outcome.cause, round(tick.outcome.t, 9)]
        return row

    def _fast_line(self, tick: Tick) -> str | None:
        """The same line as `_row` for the usual tick, by one %-format (None: take `_row`).

        Usual means finite numbers, and truth entries that are floats or short tuples/lists of
        numbers, with the same keys and lengths as the tick the template was made for. `%.6f`
        gives the same correctly rounded decimal as `round(x, 6)`, so the values read back are
        identical; commands keep their full `repr`.
        """
        truth = tick.truth
        keys = tuple(truth)
        plan = self._plans.get(keys)
        if plan is None:
            plan = self._plans[keys] = self._plan(truth)
        if not plan:
            return None
        template, n_values, skip = plan
        cmd, hum, obs = tick.robot_cmd, tick.human_cmd, tick.obs
        vals: list[Any] = [  # Observation.as_row() order
            tick.i,
            round(tick.t, 9),
            *obs.tf_map_robot,
            *obs.v_robot,
            obs.wrist_yaw,
            *obs.tf_map_human,
            *obs.v_map_human,
            obs.odom_age,
            obs.mocap_age,
            cmd.v,
            cmd.omega,
            hum.vx,
            hum.vy,
            int(tick.decided),
        ]
        for k, v in truth.items():
            if type(v) is float:
                vals.append(v)
            elif k not in skip:
                vals.extend(v)
        try:
            if len(vals) != n_values or not math.isfinite(sum(vals)):
                return None
            line = template % tuple(vals)
        except TypeError:  # a value that is not a number after all
            return None
        tail = self._tail(tick)
        if tail:
            line += "," + json.dumps(tail, separators=(",", ":"))[1:-1]
        return line + "}"

    def _plan(self, truth: Mapping[str, Any]) -> tuple[str, int, frozenset[str]] | None:
        """Template, value count and skipped keys for ticks whose truth looks like `truth`."""
        pieces, n, skip = [], 0, set()
        for k, v in truth.items():
            tp = type(v)
            if tp is float:
                pieces.append(_piece(k, -1))
                n += 1
            elif (tp is tuple or tp is list) and all(type(x) is float for x in v):
                if len(v) > SMALL and not self.debug:
                    skip.add(k)
                    continue
                pieces.append(_piece(k, len(v)))
                n += len(v)
            else:
                return None
        n_obs = len(OBSERVATION_COLUMNS)
        return _head(n_obs) + ",".join(pieces) + "}", 2 + n_obs + 5 + n, frozenset(skip)

    def _small(self, mapping: Mapping[str, Any]) -> dict[str, Any]:
        out = {}
        skip = () if self.debug else mapping.get("debug_keys", ())
        for k, v in mapping.items():
            if k in skip or k == "debug_keys":
                continue
            c = _compact(v, self.debug)
            if c is not ...:
                out[k] = c
        return out

    def close(self, outcome: Outcome | None) -> None:
        """Close `ticks.jsonl` and store the outcome in `meta.json`. Safe to call twice."""
        if self._fh is not None:
            self._fh.close()
            self._fh = None
            self._meta["outcome"] = (
                None
                if outcome is None
                else {
                    "kind": outcome.kind,
                    "cause": outcome.cause,
                    "t": outcome.t,
                    "success": outcome.success,
                }
            )
            self._meta["closed"] = datetime.now(UTC).isoformat()
            self._write_meta()


def json_default(o: Any) -> Any:
    """JSON for the values a meta or an info dict holds (numpy, tuples, sets, paths)."""
    if isinstance(o, np.ndarray | np.generic):
        return o.tolist()
    if isinstance(o, tuple | set):
        return list(o)
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON-serialisable: {type(o).__name__}")
