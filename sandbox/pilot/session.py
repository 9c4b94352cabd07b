"""The session file of one participant: what was planned, run, answered, repeated and aborted.

`recordings/STUDY/PARTICIPANT/` holds `session.json`, `study.toml` (the study file as it was
when the session began; a resumed session follows this copy) and `runs/` (one run directory per
trial attempt). `session.json` is rewritten atomically (temporary file, fsync, rename) after
every change, so a crash or a power cut leaves the last complete version, and `--resume`
continues from the first unfinished step. A trial that was running is marked `interrupted`
(its run directory is kept) and run again.

Trial attempts have a `status`:
    running      in progress (on disk only if the session stopped unexpectedly)
    done         the world ended it: goal, collision, out_of_bounds, dropped or timeout
    aborted      the experimenter ended it (a failed trial, with the reason); the step is done
    repeated     discarded by the experimenter, with the reason; the step is run again
    interrupted  the session stopped during it (crash, quit); the step is run again
"""

from __future__ import annotations

import json
import os
import re
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from sandbox.pilot.protocol import Step, Study, participant_number
from sandbox.pilot.questionnaires import check_answer, item_order
from sandbox.pilot.session_schema import SessionError, read_session_file
from sandbox.pilot.study_file import parse_study

FORMAT = 1
NAME_RE = re.compile(r"[A-Za-z0-9_-]{1,64}")
FINAL = ("done", "aborted")  # attempt statuses that complete a trial step


def check_name(text: str, what: str) -> str:
    """`text` if it is 1-64 letters, digits, '-' or '_'; raises SessionError otherwise."""
    if not NAME_RE.fullmatch(text or ""):
        raise SessionError(
            what, repr(text), "1-64 letters, digits, '-' or '_' (no paths, no spaces)"
        )
    return text


def now() -> str:
    """The wall-clock time as an ISO 8601 string with the UTC offset (sessions only)."""
    return datetime.now(UTC).isoformat(timespec="milliseconds")


def write_json_atomic(path: Path, data: Any) -> None:
    """Write JSON to `path` so that it holds either the old or the new content, never half."""
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", encoding="utf-8") as fh:
        json.dump(data, fh, indent=1)
        fh.write("\n")
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    try:  # make the rename itself durable
        fd = os.open(path.parent, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
    except OSError:
        pass


class Session:
    """One participant's session, kept in sync with `session.json` on every change."""

    def __init__(self, folder: Path, study: Study, data: dict[str, Any]) -> None:
        self.folder, self.study, self.data = folder, study, data
        self.k = int(data["k"])
        self.steps: tuple[Step, ...] = study.plan(self.k)

    # ---- creating and resuming -------------------------------------------------------------
    @classmethod
    def create(cls, root: str | Path, study: Study, participant: str, *, auto: bool) -> Session:
        """Start a new session; refuses an existing participant folder (never overwrites)."""
        check_name(study.name, "study name")
        check_name(participant, "participant")
        k = participant_number(participant)
        folder = Path(root) / study.name / participant
        if folder.exists():
            raise SessionError.saying(
                str(folder),
                "session.json",
                f"participant {participant} already has a session; use --resume to continue it, "
                "or choose another participant ID (nothing was overwritten)",
            )
        folder.mkdir(parents=True)
        (folder / "runs").mkdir()
        (folder / "study.toml").write_text(study.text, encoding="utf-8")
        order, perm = study.order_for(k)
        data: dict[str, Any] = {
            "format": FORMAT,
            "study": study.name,
            "study_file": study.source,
            "study_sha256": study.sha256,
            "participant": participant,
            "k": k,
            "auto": auto,
            "status": "in_progress",
            "created": now(),
            "updated": now(),
            "counterbalance": {"scheme": study.scheme, "permutation_index": perm},
            "order": list(order),
            "conditions": {c.id: {"label": c.label, "robot": c.robot} for c in study.conditions},
            "plan": [_step_dict(s) for s in study.plan(k)],
            "trials": [],
            "questionnaires": [],
            "events": [],
        }
        session = cls(folder, study, data)
        session.log("session_started", auto=auto)
        return session

    @classmethod
    def resume(cls, root: str | Path, study_name: str, participant: str) -> Session:
        """Reopen a session; a trial left `running` becomes `interrupted`."""
        check_name(study_name, "study name")
        check_name(participant, "participant")
        folder = Path(root) / study_name / participant
        path = folder / "session.json"
        if not path.is_file():
            raise SessionError.saying(
                str(path), "file", "no session to resume; start one without --resume"
            )
        data = read_session_file(path)
        copy = folder / "study.toml"
        try:
            text = copy.read_text(encoding="utf-8")
        except FileNotFoundError:
            raise SessionError.saying(
                str(copy), "file", "missing; a session resumes from its own copy of the study"
            ) from None
        except UnicodeDecodeError:
            raise SessionError(
                str(copy), "file", "the session's study file as UTF-8 text"
            ) from None
        study = parse_study(text, str(copy), study_name)
        session = cls(folder, study, data)
        if [_step_dict(s) for s in session.steps] != data["plan"]:
            raise SessionError.saying(
                str(path), "plan", f"no longer matches {folder / 'study.toml'}"
            )
        for trial in data["trials"]:
            if trial["status"] == "running":
                trial.update(status="interrupted", ended=None, reason="session stopped")
                session.log("trial_interrupted", step=trial["step"], run_dir=trial["run_dir"])
        data["status"] = "in_progress"
        session.log("session_resumed")
        return session

    @property
    def path(self) -> Path:
        """The session file."""
        return self.folder / "session.json"

    @property
    def runs(self) -> Path:
        """Where the trial recordings go."""
        return self.folder / "runs"

    def save(self) -> None:
        """Write `session.json` atomically."""
        self.data["updated"] = now()
        write_json_atomic(self.path, self.data)

    def log(self, kind: str, **detail: Any) -> None:
        """Record an event (pause, repeat, abort, quit, ...) with the time, and save."""
        self.data["events"].append({"t": now(), "kind": kind, **detail})
        self.save()

    # ---- progress ---------------------------------------------------------------------------
    def attempts(self, step: Step) -> list[dict[str, Any]]:
        """Every recorded attempt of a trial step, oldest first."""
        return [t for t in self.data["trials"] if t["step"] == step.index]

    def questionnaire(self, step: Step) -> dict[str, Any]:
        """The questionnaire record of a step, created (with its item order) on first use."""
        for q in self.data["questionnaires"]:
            if q["step"] == step.index:
                return q
        q = {
            "step": step.index,
            "condition": step.condition,
            "block": step.block,
            "seed": step.seed,
            "order": item_order(self.study.questionnaires, step.seed),
            "answers": {},
            "started": now(),
            "completed": None,
        }
        self.data["questionnaires"].append(q)
        self.save()
        return q

    def step_done(self, step: Step) -> bool:
        """True when a trial step has a final attempt or a questionnaire is complete."""
        if step.kind == "trial":
            return any(t["status"] in FINAL for t in self.attempts(step))
        q = next((q for q in self.data["questionnaires"] if q["step"] == step.index), None)
        return q is not None and q["completed"] is not None

    def next_step(self) -> Step | None:
        """The first unfinished step, or None when the protocol is complete."""
        return next((s for s in self.steps if not self.step_done(s)), None)

    def successes(self, block: int) -> tuple[int, int]:
        """(successful trials, trials) of the final attempts in a block of the main phase."""
        final = [
            t
            for t in self.data["trials"]
            if t["block"] == block and t["phase"] == "main" and t["status"] in FINAL
        ]
        return sum(bool(t.get("success")) for t in final), len(final)

    # ---- trials -----------------------------------------------------------------------------
    def run_name(self, step: Step) -> str:
        """Run directory name of the next attempt of `step` (`04_icmpc_side_a1`)."""
        what = step.condition or "practice"
        return f"{step.index:02d}_{what}_{step.start}_a{len(self.attempts(step)) + 1}"

    def begin_trial(
        self, step: Step, run_dir: str | Path | None, *, robot: str | None = None
    ) -> dict[str, Any]:
        """Record a trial attempt as running (call once its run directory exists); `robot`
        is the controller actually used when it is not the step's."""
        attempt = {
            "step": step.index,
            "phase": step.phase,
            "condition": step.condition,
            "block": step.block,
            "trial": step.trial,
            "start": step.start,
            "robot": robot or step.robot,
            "seed": step.seed,
            "attempt": len(self.attempts(step)) + 1,
            "run_dir": None if run_dir is None else os.path.relpath(run_dir, self.folder),
            "status": "running",
            "started": now(),
            "ended": None,
            "outcome": None,
            "cause": None,
            "t": None,
            "success": None,
            "reason": None,
        }
        self.data["trials"].append(attempt)
        self.save()
        return attempt

    def end_trial(
        self, attempt: dict[str, Any], status: str, outcome: Any = None, reason: str | None = None
    ) -> None:
        """Close an attempt with `status` (see the module docstring), its outcome and reason."""
        if status not in ("done", "aborted", "repeated", "interrupted"):
            raise ValueError(f"status: expected done/aborted/repeated/interrupted, got {status}")
        attempt.update(status=status, ended=now(), reason=reason)
        if outcome is not None:
            attempt.update(
                outcome=outcome.kind, cause=outcome.cause, t=outcome.t, success=outcome.success
            )
        self.log(f"trial_{status}", step=attempt["step"], attempt=attempt["attempt"], reason=reason)

    def repeat_last(self, step: Step, reason: str) -> bool:
        """Mark the last final attempt of `step` as `repeated` (run again); False if none."""
        final = [t for t in self.attempts(step) if t["status"] in FINAL]
        if not final:
            return False
        final[-1].update(status="repeated", reason=reason)
        self.log("trial_repeated", step=step.index, attempt=final[-1]["attempt"], reason=reason)
        return True

    # ---- answers ----------------------------------------------------------------------------
    def answer(self, step: Step, item_id: str, value: int) -> None:
        """Record one answer with its time; completes the questionnaire when all are in."""
        q = self.questionnaire(step)
        if item_id not in q["order"]:
            raise ValueError(f"{item_id}: not an item of this questionnaire")
        q["answers"][item_id] = {"value": check_answer(item_id, value), "t": now()}
        if len(q["answers"]) == len(q["order"]) and q["completed"] is None:
            q["completed"] = now()
        self.save()

    def finish(self, status: str = "complete") -> None:
        """Mark the session `complete` (or `stopped`) and save."""
        self.data["status"] = status
        self.log(f"session_{status}")


def _step_dict(step: Step) -> dict[str, Any]:
    return {
        "index": step.index,
        "kind": step.kind,
        "phase": step.phase,
        "condition": step.condition,
        "block": step.block,
        "trial": step.trial,
        "start": step.start,
        "robot": step.robot,
        "seed": step.seed,
    }
