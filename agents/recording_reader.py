"""Reading run directories back: `load_recording()` → `Recording`, and the raw pieces under it.

`read_meta` gives `meta.json` as a dict and `read_tick_rows` the tick objects of `ticks.jsonl`
(the format is described in `agents.recording`, which writes it and re-exports every name here).
A recording cut short by a crash loads up to its last complete line; anything else that is not a
run directory raises `RecordingError` naming the file, the line and what was expected.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from agents.types import OBSERVATION_COLUMNS, Event, Outcome


@dataclass
class Recording:
    """A run directory read back into numpy arrays (one row per tick)."""

    path: Path
    meta: dict[str, Any]
    t: np.ndarray  # (n,) s
    obs: np.ndarray  # (n, 13) in meta["columns"]["obs"] order
    robot_cmd: np.ndarray  # (n, 2) v m/s, omega rad/s
    human_cmd: np.ndarray  # (n, 2) m/s, map frame
    decided: np.ndarray  # (n,) bool
    truth: dict[str, np.ndarray]  # name -> (n, ...) float, NaN where missing
    agent: dict[str, np.ndarray]  # name -> (n_decided, ...) float, one row per planning tick
    agent_t: np.ndarray  # (n_decided,) s
    events: list[Event] = field(default_factory=list)
    outcome: Outcome | None = None

    def column(self, name: str) -> np.ndarray:
        """One observation column by name, e.g. `rec.column("human_x")`."""
        return self.obs[:, list(self.meta["columns"]["obs"]).index(name)]


class RecordingError(ValueError):
    """A run directory that cannot be read; names the file and line."""


def _stack(rows: list[Any]) -> np.ndarray:
    try:
        return np.array([np.nan if r is None else r for r in rows], dtype=float)
    except ValueError:  # ragged: keep what has the most common shape
        return np.array([np.nan] * len(rows))


def read_meta(path: str | Path) -> dict[str, Any]:
    """The `meta.json` of a run directory as a dict; RecordingError names what is wrong."""
    p = Path(path)
    try:
        meta = json.loads((p / "meta.json").read_text(encoding="utf-8"))
    except (FileNotFoundError, NotADirectoryError):
        raise RecordingError(f"{p}: no meta.json (not a run directory)") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise RecordingError(f"{p / 'meta.json'}: expected JSON ({exc})") from None
    if not isinstance(meta, dict):
        raise RecordingError(f"{p / 'meta.json'}: expected a JSON object")
    return meta


TICK_KEYS = frozenset(("i", "t", "obs", "u", "h", "d"))


def read_tick_rows(path: str | Path) -> list[dict[str, Any]]:
    """The tick objects of `ticks.jsonl`, in order; a last line cut short by a crash is dropped.

    Raises:
        RecordingError: naming the file and line of anything else that is not a tick.
    """
    ticks = Path(path) / "ticks.jsonl"
    rows = []
    try:
        with open(ticks, encoding="utf-8") as fh:
            for n, line in enumerate(fh, 1):
                if not line.strip():
                    continue
                try:
                    row = json.loads(line)
                except json.JSONDecodeError:
                    if line.endswith("\n"):
                        raise RecordingError(f"{ticks}:{n}: expected a JSON object") from None
                    break  # a last line cut short by a crash
                if not (isinstance(row, dict) and row.keys() >= TICK_KEYS):
                    keys = ", ".join(sorted(TICK_KEYS))
                    raise RecordingError(f"{ticks}:{n}: expected a tick object with {keys}")
                rows.append(row)
    except (FileNotFoundError, NotADirectoryError):
        raise RecordingError(f"{ticks}: missing (not a complete run directory)") from None
    except UnicodeDecodeError:
        raise RecordingError(f"{ticks}: expected UTF-8 JSON lines") from None
    return rows


def load_recording(path: str | Path) -> Recording:
    """Read a run directory written by `RunRecorder` (a recording cut short by a crash included)."""
    p = Path(path)
    meta = read_meta(p)
    rows = read_tick_rows(p)
    truth_keys = sorted({k for r in rows for k in r.get("truth", {})})
    agent_rows = [r for r in rows if "agent" in r]
    agent_keys = sorted({k for r in agent_rows for k in r["agent"]})
    events = [Event(*e) for r in rows for e in r.get("ev", [])]
    out = next((Outcome(*r["outcome"]) for r in reversed(rows) if "outcome" in r), None)
    return Recording(
        path=p,
        meta=meta,
        t=np.array([r["t"] for r in rows], dtype=float),
        obs=np.array(
            [[np.nan if x is None else x for x in r["obs"]] for r in rows], dtype=float
        ).reshape(len(rows), -1 if rows else len(OBSERVATION_COLUMNS)),
        robot_cmd=np.array([r["u"] for r in rows], dtype=float).reshape(-1, 2),
        human_cmd=np.array([r["h"] for r in rows], dtype=float).reshape(-1, 2),
        decided=np.array([bool(r["d"]) for r in rows], dtype=bool),
        truth={k: _stack([r.get("truth", {}).get(k) for r in rows]) for k in truth_keys},
        agent={k: _stack([r["agent"].get(k) for r in agent_rows]) for k in agent_keys},
        agent_t=np.array([r["t"] for r in agent_rows], dtype=float),
        events=events,
        outcome=out,
    )
