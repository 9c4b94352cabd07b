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
files small (the text of a line: `agents.recording_lines`). Lines are written in batches of
`BATCH` ticks; the file is written and flushed at least once a second of wall time and closed
on every ending.

Reading lives in `agents.recording_reader`; its names (`load_recording`, `Recording`,
`RecordingError`, `read_meta`, `read_tick_rows`, `TICK_KEYS`) are importable from here too.
"""

from __future__ import annotations

import contextlib
import functools
import json
import os
import platform
import re
import time
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from agents.recording_lines import DIGITS, SMALL, TickLines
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
BATCH = 64  # ticks whose lines are made and written together (at least once a second)


def slug(text: str) -> str:
    """A file-name-safe version of a name (`committed:left` → `committed-left`)."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "-", text).strip("-") or "x"


def versions() -> dict[str, str]:
    """Versions of the interpreter and the numeric libraries, for meta.json."""
    return dict(_versions())


@functools.cache
def _versions() -> dict[str, str]:
    """`versions()`, looked up once a process (the package metadata takes about a ms)."""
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
        self._lines = TickLines(debug)
        self._pending: list[tuple[Tick, dict[str, Any] | None]] = []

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
        # binary: the lines are made as ASCII bytes (agents.recording_lines), written as made
        self._fh = open(path / "ticks.jsonl", "wb")  # noqa: SIM115
        self._pending.clear()
        self._last_flush = time.monotonic()

    def _write_meta(self) -> None:
        assert self.path is not None
        tmp = self.path / "meta.json.tmp"
        tmp.write_text(
            json.dumps(self._meta, indent=1, default=json_default) + "\n", encoding="utf-8"
        )
        os.replace(tmp, self.path / "meta.json")

    def write(self, tick: Tick) -> None:
        """Append one tick; its line is made and written with the next batch of `BATCH`
        ticks, and at least once a second of wall time (then flushed)."""
        if self._fh is None:
            return
        # what the tick's own objects do not fix (the decision info) is copied now
        pending = self._pending
        if tick.decided or tick.events or tick.outcome is not None:
            pending.append((tick, self._lines.tail(tick)))
        else:  # most ticks: nothing beyond the numbers (the test `tail` makes, first)
            pending.append((tick, None))
        if len(pending) >= BATCH:
            self._drain()
        if time.monotonic() - self._last_flush >= 1.0:
            self.flush()

    def flush(self) -> None:
        """Write the pending ticks' lines and flush the file (what a crash would leave)."""
        if self._fh is not None:
            self._drain()
            self._fh.flush()
            self._last_flush = time.monotonic()

    def _drain(self) -> None:
        """Write the lines of the pending ticks, in one write (made in one go, the formatting
        runs at the speed of a warm loop; an interrupt while they are made loses nothing, and
        a line is never cut by one)."""
        pending = self._pending
        if pending:
            text = self._lines.block(pending)
            try:
                self._fh.write(text)
            finally:
                pending.clear()

    def __del__(self) -> None:
        # a recorder dropped without close leaves every tick it was given, as an unclosed file
        # leaves every line written to it
        if getattr(self, "_fh", None) is not None and self._pending:
            with contextlib.suppress(Exception):  # nothing to report to from a finaliser
                self._drain()

    def _row(self, tick: Tick) -> dict[str, Any]:
        """The tick as the JSON object of one line (the general path)."""
        return self._lines.row(tick, self._lines.tail(tick))

    def _fast_line(self, tick: Tick) -> str | None:
        """The same line as `_row` for the usual tick, by one %-format (None: take `_row`)."""
        return self._lines.fast_line(tick, self._lines.tail(tick))

    def close(self, outcome: Outcome | None) -> None:
        """Close `ticks.jsonl` and store the outcome in `meta.json`. Safe to call twice."""
        if self._fh is not None:
            try:
                self._drain()
            finally:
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
