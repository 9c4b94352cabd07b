"""The text of one line of `ticks.jsonl` (the format `agents.recording` describes).

`TickLines.tail(tick)` takes what a line holds beyond the tick's numbers (the decision info,
rounded, on planning ticks; the events; the outcome) as plain JSON-ready values, so that a line
can be made later from the tick and its tail. `TickLines.block(pending)` makes the lines of a
batch of (tick, tail) pairs as the bytes of the file (`line(tick, tail)`: one line as text):
the usual tick by one %-format of a template made once per truth layout, anything else through
`json.dumps` of `row(tick, tail)`. Both give the same values back: `%.6f` is the same correctly
rounded decimal as `round(x, 6)`; commands keep their full `repr`. The templates are bytes (a
line is ASCII: `json.dumps` escapes the rest), which format about a sixth faster than text.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from agents.types import OBSERVATION_COLUMNS, Tick

__all__ = ["DIGITS", "SMALL", "TickLines"]

DIGITS = 6
SMALL = 32  # entries of Decision.info with at most this many numbers are recorded by default

_Gather = Callable[[Tick], tuple[Any, ...]]
# the line's template up to its truth (bytes), the same closed with its newline, the gatherer and
# the number of values
_Plan = tuple[bytes, bytes, _Gather, int]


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


def _gatherer(entries: list[tuple[str, int]]) -> _Gather:
    """A function of a tick returning the values of its line's template, the truth entries in
    the order of `entries` (key, -1 for a float or the length of a list): one tuple built at
    once, made once per truth layout."""
    scope: dict[str, Any] = {"round": round, "int": int}
    items = []
    for k, (key, n) in enumerate(entries):
        scope[f"_k{k}"] = key
        items.append(f"truth[_k{k}]" if n < 0 else f"*truth[_k{k}]")
    exec(
        "def gather(tick):\n"
        "    obs, cmd, hum, truth = tick.obs, tick.robot_cmd, tick.human_cmd, tick.truth\n"
        "    return (tick.i, round(tick.t, 9), *obs.tf_map_robot, *obs.v_robot, obs.wrist_yaw,\n"
        "        *obs.tf_map_human, *obs.v_map_human, obs.odom_age, obs.mocap_age,\n"
        "        cmd.v, cmd.omega, hum.vx, hum.vy, int(tick.decided),\n"
        f"        {''.join(item + ', ' for item in items)})\n",
        scope,
    )
    return scope["gather"]  # type: ignore[no-any-return]


class TickLines:
    """Lines of `ticks.jsonl` for one recording (`debug`: keep every array of the info)."""

    def __init__(self, debug: bool = False) -> None:
        self.debug = debug
        self._plans: dict[tuple[str, ...], _Plan | None] = {}

    def tail(self, tick: Tick) -> dict[str, Any] | None:
        """The entries after the truth (`agent`, `ev`, `outcome`) as JSON-ready copies, or
        None when the tick has none."""
        if not (tick.decided or tick.events or tick.outcome is not None):
            return None
        row: dict[str, Any] = {}
        if tick.decided:
            row["agent"] = self.small(tick.info)
        if tick.events:
            row["ev"] = [[round(e.t, 9), e.kind, e.cause] for e in tick.events]
        if tick.outcome is not None:
            row["outcome"] = [tick.outcome.kind, tick.outcome.cause, round(tick.outcome.t, 9)]
        return row

    def line(self, tick: Tick, tail: dict[str, Any] | None) -> str:
        """The line of `tick` with its `tail` (from `tail(tick)`), without the newline."""
        return self.block([(tick, tail)])[:-1].decode("ascii")

    def block(self, pending: Sequence[tuple[Tick, dict[str, Any] | None]]) -> bytes:
        """The lines (each with its newline) of the (tick, tail) pairs, as the file's bytes."""
        out = []
        keys, plan = None, None
        fast, dumps = self._fast, json.dumps
        for tick, tail in pending:
            if (k := tuple(tick.truth)) != keys:  # the plan of the layout before, or looked up
                keys, plan = k, self._plan_for(tick.truth, k)
            line = fast(tick, tail, plan) if plan else None
            if line is None:
                line = dumps(self.row(tick, tail), separators=(",", ":")).encode("ascii") + b"\n"
            out.append(line)
        return b"".join(out)

    def row(self, tick: Tick, tail: dict[str, Any] | None) -> dict[str, Any]:
        """The tick as the JSON object of one line (the general path)."""
        row: dict[str, Any] = {
            "i": tick.i,
            "t": round(tick.t, 9),
            "obs": [_r(x) for x in tick.obs.as_row()],
            "u": [tick.robot_cmd.v, tick.robot_cmd.omega],
            "h": [tick.human_cmd.vx, tick.human_cmd.vy],
            "d": int(tick.decided),
            "truth": self.small(tick.truth),
        }
        if tail:
            row.update(tail)
        return row

    def fast_line(self, tick: Tick, tail: dict[str, Any] | None) -> str | None:
        """The same line as `row` for the usual tick, by one %-format (None: take `row`).

        Usual means finite numbers, and truth entries that are floats or short tuples/lists of
        numbers, with the same keys and lengths as the tick the template was made for.
        """
        plan = self._plan_for(tick.truth, tuple(tick.truth))
        line = self._fast(tick, tail, plan) if plan else None
        return None if line is None else line[:-1].decode("ascii")

    def _plan_for(self, truth: Mapping[str, Any], keys: tuple[str, ...]) -> _Plan | None:
        """The plan of ticks whose truth has `keys`, made from `truth` the first time."""
        plan = self._plans.get(keys)
        if plan is None:
            plan = self._plans[keys] = self._plan(truth)
        return plan

    def _fast(self, tick: Tick, tail: dict[str, Any] | None, plan: _Plan) -> bytes | None:
        """The line of a usual tick with its newline, by one %-format of the plan's template;
        None when the tick is not usual after all."""
        template, closed, gather, n_values = plan
        try:
            vals = gather(tick)  # Observation.as_row() order
            if len(vals) != n_values or not math.isfinite(sum(vals)):
                return None
            if not tail:
                return closed % vals
            line = template % vals
        except TypeError:  # a value that is not a number after all
            return None
        return line + b"," + json.dumps(tail, separators=(",", ":"))[1:-1].encode("ascii") + b"}\n"

    def _plan(self, truth: Mapping[str, Any]) -> _Plan | None:
        """Template, gatherer and value count for ticks whose truth looks like `truth`."""
        pieces, entries = [], []
        for k, v in truth.items():
            tp = type(v)
            if tp is float:
                pieces.append(_piece(k, -1))
                entries.append((k, -1))
            elif (tp is tuple or tp is list) and all(type(x) is float for x in v):
                if len(v) > SMALL and not self.debug:
                    continue
                pieces.append(_piece(k, len(v)))
                entries.append((k, len(v)))
            else:
                return None
        n_obs, n = len(OBSERVATION_COLUMNS), sum(1 if m < 0 else m for _, m in entries)
        template = (_head(n_obs) + ",".join(pieces) + "}").encode("ascii")
        return template, template + b"}\n", _gatherer(entries), 2 + n_obs + 5 + n

    def small(self, mapping: Mapping[str, Any]) -> dict[str, Any]:
        """The entries of an info or truth mapping worth recording, rounded (see `_compact`)."""
        out = {}
        skip = () if self.debug else mapping.get("debug_keys", ())
        for k, v in mapping.items():
            if k in skip or k == "debug_keys":
                continue
            c = _compact(v, self.debug)
            if c is not ...:
                out[k] = c
        return out
