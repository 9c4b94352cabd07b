"""The shape of a pilot's `session.json`, checked before a session is resumed or analysed.

A session file is written by `Session` only (atomically), so a file of another shape was edited
by hand or written by something else; `session_shape_problem` says what is wrong with it, in
the words of the file's own keys, instead of letting a KeyError surface deep in the analysis.
"""

from __future__ import annotations

from typing import Any

__all__ = ["session_shape_problem"]

# key -> (type, what it is), at the top of the file
TOP: dict[str, tuple[type | tuple[type, ...], str]] = {
    "participant": (str, "the participant ID"),
    "k": (int, "the participant number"),
    "status": (str, "in_progress, complete or stopped"),
    "order": (list, "the condition order"),
    "conditions": (dict, "the conditions by id"),
    "plan": (list, "the planned steps"),
    "trials": (list, "the trial attempts"),
    "questionnaires": (list, "the questionnaires answered"),
    "events": (list, "the session's events"),
}
TRIAL_KEYS = ("step", "status", "phase", "block", "attempt")
QUESTIONNAIRE_KEYS = ("step", "answers", "order", "completed")


def session_shape_problem(data: Any) -> str | None:
    """What keeps `data` from being a session (`key: expected ...`), or None when it is one."""
    if not isinstance(data, dict):
        return f"(document): expected a JSON object, got {type(data).__name__}"
    for key, (kind, what) in TOP.items():
        if key not in data:
            return f"{key}: expected {what} (the key is missing)"
        value = data[key]
        if not isinstance(value, kind) or isinstance(value, bool):
            return f"{key}: expected {what} as a {_name(kind)}, got {value!r:.60}"
    for name, keys in (("trials", TRIAL_KEYS), ("questionnaires", QUESTIONNAIRE_KEYS)):
        for i, entry in enumerate(data[name]):
            if not isinstance(entry, dict):
                return f"{name}[{i}]: expected an object, got {entry!r:.60}"
            missing = [k for k in keys if k not in entry]
            if missing:
                return f"{name}[{i}]: expected the keys {', '.join(keys)}; missing {missing[0]}"
    return None


def _name(kind: type | tuple[type, ...]) -> str:
    names = {str: "string", int: "whole number", list: "list", dict: "object"}
    kinds = kind if isinstance(kind, tuple) else (kind,)
    return " or ".join(names.get(k, k.__name__) for k in kinds)
