"""A sweep's `trials.csv`: one row per trial, every setting of its cell, every metric.

Columns: the design (`cell`, one column per grid key named as the key, e.g. `icmpc.w_ent`,
`study_seed`, `participant`, `robot`, `start`, `position`, `human`, `order`, `seed` — the trial
seed —, `key`), how the trial ended (`outcome`, `cause`, `success`, `completion_time_s`,
`sim_time_s`, `ticks`, `wall_time_s`, `recording` relative to the sweep folder, `shared`: the
number of cells whose trial this same run is), the person (`person_kind`, `person_hesitant`)
and every metric of `sandbox.analysis.metrics.trial_metrics` (lists such as `winding` joined
with `;`; a metric this list does not know goes into `extra` as JSON).

Values: numbers at full precision (`repr`), `true`/`false`, an empty field for none, text on
one line. pandas (`pd.read_csv`) and DuckDB (`read_csv_auto`; quote the dotted grid columns,
`"icmpc.w_ent"`) read it as is. Rows are appended as trials finish, each batch of rows one
write followed by an fsync, so a kill loses at most the rows being written; `read_rows` drops a
last line cut short. When the sweep ends the file is rewritten in plan order, one row per trial.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

__all__ = ["METRIC_COLUMNS", "columns", "format_row", "read_rows", "rewrite", "append_rows"]

DESIGN = ("study_seed", "participant", "robot", "start", "position", "human", "order", "seed")
RUN = (
    "key",
    "outcome",
    "cause",
    "success",
    "completion_time_s",
    "sim_time_s",
    "ticks",
    "wall_time_s",
    "recording",
    "shared",
    "person_kind",
    "person_hesitant",
)
METRIC_COLUMNS = (
    "end_time_s",
    "accel_mps2",
    "path_stick_m",
    "path_human_m",
    "path_robot_m",
    "winding",
    "side",
    "clearance_stick_m",
    "clearance_robot_m",
    "clearance_human_m",
    "force_wrist_mean_n",
    "force_wrist_p95_n",
    "force_wrist_max_n",
    "force_hand_mean_n",
    "force_hand_p95_n",
    "force_hand_max_n",
    "entropy_source",
    "entropy_mean_bits",
    "t_low_entropy_s",
    "zigzags",
    "plan_ms_median",
    "plan_ms_p99",
    "deadline_misses",
    "plans",
)
# metric keys already in RUN, or a repeat of another column (`sides` of `side`)
NOT_METRIC_COLUMNS = ("outcome", "cause", "success", "completion_time_s", "sides")


def columns(grid_keys: Sequence[str]) -> list[str]:
    """The header of a sweep with these grid keys."""
    return ["cell", *grid_keys, *DESIGN, *RUN, *METRIC_COLUMNS, "extra"]


def _text(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    if isinstance(value, list | tuple):
        return ";".join(_text(v) for v in value)
    return " ".join(str(value).split()) if isinstance(value, str) else str(value)


def format_row(design: dict[str, Any], row: dict[str, Any], header: Sequence[str]) -> list[str]:
    """One CSV record: `design` (cell, settings, who and which condition) and the trial `row`
    (`sandbox.simstudy.batch.run_job`'s), in `header` order."""
    metrics = dict(row.get("metrics") or {})
    person = row.get("person") or {}
    values: dict[str, Any] = {
        **{k: row.get(k) for k in RUN},
        "person_kind": person.get("kind"),
        "person_hesitant": person.get("hesitant"),
        **{k: metrics.get(k) for k in METRIC_COLUMNS},
        **design,
    }
    extra = {
        k: v for k, v in metrics.items() if k not in METRIC_COLUMNS and k not in NOT_METRIC_COLUMNS
    }
    values["extra"] = json.dumps(extra, sort_keys=True) if extra else None
    return [_text(values.get(name)) for name in header]


def _lines(records: Iterable[Sequence[str]]) -> str:
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerows(records)
    return buf.getvalue()


def append_rows(path: Path, records: Sequence[Sequence[str]]) -> None:
    """Append records with one write, then flush and fsync (the header when the file is new)."""
    with open(path, "a", encoding="utf-8", newline="") as fh:
        fh.write(_lines(records))
        fh.flush()
        os.fsync(fh.fileno())


def read_rows(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    """(header, rows) of a trials.csv; a last line cut short by a kill is dropped from the
    file. A missing or empty file has no header."""
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        return [], []
    if data and not data.endswith(b"\n"):
        data = data[: data.rfind(b"\n") + 1]
        with open(path, "r+b") as fh:
            fh.truncate(len(data))
    reader = csv.reader(io.StringIO(data.decode("utf-8")))
    header = next(reader, [])
    rows = [dict(zip(header, rec, strict=False)) for rec in reader if len(rec) == len(header)]
    return header, rows


def rewrite(path: Path, header: Sequence[str], rows: Iterable[dict[str, str]]) -> None:
    """Write the file anew from `rows` (through a temporary file renamed into place)."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(
        _lines([list(header), *([r.get(h, "") for h in header] for r in rows)]), encoding="utf-8"
    )
    os.replace(tmp, path)
