"""Session files: names, never overwriting, atomic saves, resume, repeats and answers."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from sandbox.pilot.session import Session, SessionError, check_name
from sandbox.pilot.study_file import parse_study

STUDY = """
max_time = 2.0
[practice]
rounds = 1
robot = "stop"
[conditions.a]
robot = "stop"
[conditions.b]
robot = "straight"
"""


@pytest.fixture
def study():  # type: ignore[no-untyped-def]
    return parse_study(STUDY, "studies/t.toml", "t")


@pytest.mark.parametrize("bad", ["../x", "a/b", "P 07", "", ".", "P07;rm", "é", "x" * 65])
def test_bad_names_are_refused(bad: str) -> None:
    with pytest.raises(SessionError, match="letters, digits"):
        check_name(bad, "participant")


def test_good_names_pass() -> None:
    for ok in ("P07", "pilot_2-b", "S1"):
        assert check_name(ok, "participant") == ok


def test_an_existing_participant_is_never_overwritten(tmp_path: Path, study) -> None:  # type: ignore[no-untyped-def]
    s = Session.create(tmp_path, study, "P01", auto=True)
    s.log("marker")
    before = s.path.read_bytes()
    with pytest.raises(SessionError, match="already has a session; use --resume"):
        Session.create(tmp_path, study, "P01", auto=True)
    assert s.path.read_bytes() == before
    with pytest.raises(SessionError, match="no session to resume"):
        Session.resume(tmp_path, "t", "P02")
    with pytest.raises(SessionError):
        Session.resume(tmp_path, "t", "../P01")


def test_the_session_file_is_complete_json_after_every_change(tmp_path: Path, study) -> None:  # type: ignore[no-untyped-def]
    s = Session.create(tmp_path, study, "P02", auto=False)
    data = json.loads(s.path.read_text())
    assert data["participant"] == "P02" and data["k"] == 2
    assert data["order"] == ["a", "b"]  # 2 mod 2! = 0: the file's order
    assert [p["kind"] for p in data["plan"]] == ["trial"] + (["trial"] * 3 + ["questionnaire"]) * 2
    assert (s.folder / "study.toml").read_text() == STUDY
    step = s.next_step()
    attempt = s.begin_trial(step, s.runs / "x")
    assert json.loads(s.path.read_text())["trials"][0]["status"] == "running"
    assert attempt["run_dir"] == "runs/x"
    assert not list(s.folder.glob("*.tmp"))


def test_resume_marks_the_running_trial_interrupted_and_runs_it_again(
    tmp_path: Path, study
) -> None:  # type: ignore[no-untyped-def]
    s = Session.create(tmp_path, study, "P03", auto=True)
    practice = s.next_step()
    done = s.begin_trial(practice, s.runs / "p")
    s.end_trial(done, "done")
    main = s.next_step()
    s.begin_trial(main, s.runs / "m1")  # then the power goes
    r = Session.resume(tmp_path, "t", "P03")
    trials = r.data["trials"]
    assert [t["status"] for t in trials] == ["done", "interrupted"]
    assert trials[1]["run_dir"] == "runs/m1"  # kept, not deleted
    assert r.next_step() == main and r.run_name(main).endswith("_a2")
    kinds = [e["kind"] for e in r.data["events"]]
    assert kinds[-2:] == ["trial_interrupted", "session_resumed"]
    # the session follows its own copy of the study file
    assert r.study.text == STUDY


def test_repeat_and_abort(tmp_path: Path, study) -> None:  # type: ignore[no-untyped-def]
    s = Session.create(tmp_path, study, "P04", auto=True)
    step = s.next_step()
    a1 = s.begin_trial(step, None)
    s.end_trial(a1, "done")
    assert s.next_step() != step
    assert s.repeat_last(step, "participant let go")
    assert s.next_step() == step and a1["status"] == "repeated" and a1["reason"]
    a2 = s.begin_trial(step, None)
    s.end_trial(a2, "aborted", reason="safety")
    assert s.next_step() != step  # an aborted trial is a finished (failed) trial
    with pytest.raises(ValueError):
        s.end_trial(a2, "finished")


def test_answers_are_validated_timed_and_complete_the_questionnaire(tmp_path: Path, study) -> None:  # type: ignore[no-untyped-def]
    s = Session.create(tmp_path, study, "P05", auto=True)
    q_step = next(st for st in s.steps if st.kind == "questionnaire")
    q = s.questionnaire(q_step)
    assert len(q["order"]) == 25 and q["seed"] == q_step.seed
    with pytest.raises(ValueError):
        s.answer(q_step, q["order"][0], 0)
    with pytest.raises(ValueError, match="not an item"):
        s.answer(q_step, "rosas.shiny", 3)
    for item in q["order"]:
        s.answer(q_step, item, 4)
    saved = json.loads(s.path.read_text())["questionnaires"][0]
    assert saved["completed"] is not None and len(saved["answers"]) == 25
    assert all("t" in a and a["value"] == 4 for a in saved["answers"].values())
    assert s.step_done(q_step)
