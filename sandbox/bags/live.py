"""`BagRecorder`: a run recorder that also writes the trial as a bag while it runs.

It wraps the `RunRecorder` of a trial (the run directory stays the primary record) and writes
every tick to the bag `RUN/bag/` as well, in the layout of `sandbox.bags`, flushed at least every
`flush_every` s of wall time (0.5 s by default, so a crash keeps all but the last second). The
robot's payload (`agents/`) never imports rosbags: `main.py robot --bag` composes this recorder
around the session's own one (sandbox/cli/robot.py).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from agents.recording import SMALL, RunRecorder, read_meta
from agents.types import Outcome, Tick
from sandbox.bags import require_rosbags
from sandbox.bags.writer import BagWriter

FLUSH_EVERY_S = 0.5  # s of wall time


def _plain(value: Any, debug: bool) -> Any:
    """A JSON-ready copy of an info or truth value, or `...` to leave it out (as the recorder)."""
    if isinstance(value, bool | str | int) or value is None:
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, tuple | list) and all(isinstance(v, int | float) for v in value):
        return [float(v) for v in value] if len(value) <= SMALL or debug else ...
    if isinstance(value, np.ndarray | np.generic):
        arr = np.asarray(value)
        if arr.dtype.kind in "biuf" and (arr.size <= SMALL or debug):
            return np.where(np.isfinite(arr), arr, np.nan).astype(float).tolist()
    return ...


def _entries(mapping: Mapping[str, Any], debug: bool) -> dict[str, Any]:
    skip = () if debug else tuple(mapping.get("debug_keys", ()))
    out = {}
    for k, v in mapping.items():
        if k == "debug_keys" or k in skip:
            continue
        c = _plain(v, debug)
        if c is not ...:
            out[k] = c
    return out


def tick_row(tick: Tick, debug: bool = False) -> dict[str, Any]:
    """The tick as the object a line of ticks.jsonl holds (full precision)."""
    row: dict[str, Any] = {
        "i": tick.i,
        "t": round(tick.t, 9),
        "obs": tick.obs.as_row(),
        "u": [tick.robot_cmd.v, tick.robot_cmd.omega],
        "h": [tick.human_cmd.vx, tick.human_cmd.vy],
        "d": int(tick.decided),
        "truth": _entries(tick.truth, debug),
    }
    if tick.decided:
        row["agent"] = _entries(tick.info, debug)
    if tick.events:
        row["ev"] = [[round(e.t, 9), e.kind, e.cause] for e in tick.events]
    if tick.outcome is not None:
        o = tick.outcome
        row["outcome"] = [o.kind, o.cause, round(o.t, 9)]
    return row


class BagRecorder:
    """Recorder: `run` (a RunRecorder) plus the same trial as a bag at `RUN/bag`."""

    def __init__(
        self, run: RunRecorder, storage: str = "mcap", flush_every: float = FLUSH_EVERY_S
    ) -> None:
        require_rosbags()  # before the trial starts: say how to install, move nothing
        self.run, self.storage, self.flush_every = run, storage, flush_every
        self.bag: BagWriter | None = None

    @property
    def path(self) -> Path | None:
        """The run directory (as `RunRecorder.path`)."""
        return self.run.path

    @property
    def bag_path(self) -> Path | None:
        """The bag folder, once open."""
        return None if self.bag is None else self.bag.path

    def open(self, meta: dict[str, Any]) -> None:
        """Open the run directory, then the bag inside it with the same meta.json."""
        self.run.open(meta)
        assert self.run.path is not None
        full = read_meta(self.run.path)
        self.bag = BagWriter(
            self.run.path / "bag", full, self.storage, flush_every=self.flush_every
        )
        self.bag.open()

    def write(self, tick: Tick) -> None:
        """Append the tick to both."""
        self.run.write(tick)
        if self.bag is not None:
            self.bag.write_row(tick_row(tick, self.run.debug))

    def close(self, outcome: Outcome | None) -> None:
        """Close both (the bag even when the run directory fails to close). Safe twice."""
        try:
            self.run.close(outcome)
        finally:
            if self.bag is not None:
                self.bag.close()
