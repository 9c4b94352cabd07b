"""Reading a pilot's `session.json`, checked before a session is resumed or analysed.

A session file is written by `Session` only (atomically), so a file of another shape was edited
by hand or written by something else; `read_session_file` says what is wrong with it in the
words of the file's own keys (through the shared table reader, `scenes.toml_table.Table`)
instead of letting a KeyError surface deep in the analysis.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from sandbox.analysis import StudyError
from scenes.toml_table import MISSING, Table

__all__ = ["SessionError", "check_session", "read_session_file"]


class SessionError(StudyError):
    """A session that cannot be started, resumed or analysed: `file: key: expected ...`."""


# key -> what it is, at the top of the file
TOP = {
    "participant": "the participant ID",
    "k": "the participant number",
    "status": "in_progress, complete or stopped",
    "order": "the condition order",
    "conditions": "the conditions by id",
    "plan": "the planned steps",
    "trials": "the trial attempts",
    "questionnaires": "the questionnaires answered",
    "events": "the session's events",
}
TRIAL_KEYS = ("step", "status", "phase", "block", "attempt")
QUESTIONNAIRE_KEYS = ("step", "answers", "order", "completed")


def check_session(data: Any, source: str) -> dict[str, Any]:
    """`data` if it has a session's shape, else a `SessionError` naming the first bad key."""
    top = Table(source, data, "", None, error=SessionError, what="a JSON object")
    top.text("participant", MISSING, TOP["participant"])
    top.integer("k", MISSING)
    top.text("status", MISSING, TOP["status"])
    top.array("order", MISSING, f"{TOP['order']} as a list")
    top.table("conditions", None, MISSING, f"{TOP['conditions']} as an object")
    for name in ("plan", "trials", "questionnaires", "events"):
        top.array(name, MISSING, f"{TOP[name]} as a list")
    for name, keys in (("trials", TRIAL_KEYS), ("questionnaires", QUESTIONNAIRE_KEYS)):
        for i, entry in enumerate(top.value[name]):
            t = Table(source, entry, f"{name}[{i}]", None, error=SessionError, what="an object")
            for key in keys:
                t.get(key, MISSING, f"the keys {', '.join(keys)}")
    return top.value


def read_session_file(path: Path) -> dict[str, Any]:
    """Read and check `session.json` at `path`.

    Raises:
        SessionError: the file is not UTF-8 JSON, or not of a session's shape.
    """
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise SessionError(str(path), "file", f"a session file in JSON ({exc})") from None
    return check_session(data, str(path))
