"""`pilot --auto` end to end, and resuming after a crash or a kill loses nothing recorded."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

from agents.registry import HUMANS, make_human
from sandbox.cli import main
from sandbox.pilot.run import run_auto
from sandbox.pilot.session import Session
from sandbox.pilot.study_file import load_study
from tests.short_study import short_study

ROOT = Path(__file__).resolve().parents[1]


def write_study(tmp_path: Path, max_time: float = 1.5) -> Path:
    path = tmp_path / "short.toml"
    path.write_text(short_study(max_time), encoding="utf-8")
    return path


def test_auto_session_end_to_end(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    study = write_study(tmp_path)
    out = tmp_path / "rec"
    args = ["pilot", "--study", str(study), "--participant", "P01", "--auto", "--out", str(out)]
    assert main(args) == 0
    assert "session complete" in capsys.readouterr().out
    folder = out / "short" / "P01"
    data = json.loads((folder / "session.json").read_text())
    assert data["status"] == "complete" and data["order"] == ["vanilla", "icmpc"]  # 1 mod 2
    trials = data["trials"]
    assert [t["status"] for t in trials] == ["done"] * 7
    assert trials[0]["robot"] == "stop" and trials[0]["phase"] == "practice"
    for t in trials:
        meta = json.loads((folder / t["run_dir"] / "meta.json").read_text())
        assert meta["outcome"]["kind"] == t["outcome"]
        assert meta["pilot"]["participant"] == "P01" and meta["pilot"]["step"] == t["step"]
        assert meta["robot"]["spec"] == t["robot"] and meta["seed"] == t["seed"]
    qs = data["questionnaires"]
    assert [q["condition"] for q in qs] == ["vanilla", "icmpc"]
    assert all(len(q["answers"]) == 25 and q["completed"] for q in qs)
    assert qs[0]["order"] != qs[1]["order"]  # seeded per condition
    # the same participant again is refused, and nothing is touched
    before = (folder / "session.json").read_bytes()
    assert main(args) == 2
    assert "already has a session" in capsys.readouterr().err
    assert (folder / "session.json").read_bytes() == before


class Crashing:
    """A committed person that raises after `after` reads in its `nth` trial (from 1)."""

    name = "crashing"
    config = None
    trials = 0

    def __init__(self, nth: int, after: int) -> None:
        self.inner = make_human("committed:left")
        self.nth, self.after, self.reads = nth, after, 0

    def reset(self, scene: Any, start: str, rng: Any) -> None:
        Crashing.trials += 1
        self.reads = 0
        self.inner.reset(scene, start, rng)

    def read(self, obs: Any) -> Any:
        self.reads += 1
        if Crashing.trials == self.nth and self.reads > self.after:
            raise RuntimeError("injected failure")
        return self.inner.read(obs)


def make_crashing(variant: str | None, overrides: Any) -> Crashing:
    return Crashing(3, 40)


def test_an_exception_mid_trial_is_marked_interrupted_and_resume_completes(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    study = load_study(write_study(tmp_path))
    monkeypatch.setitem(HUMANS, "crashing", f"{__name__}:make_crashing")
    monkeypatch.setattr(Crashing, "trials", 0)
    session = Session.create(tmp_path, study, "P02", auto=True)
    monkeypatch.setattr("sandbox.pilot.run.auto_human", lambda s: "crashing")
    with pytest.raises(RuntimeError, match="injected"):
        run_auto(session, say=lambda _: None)
    before = json.loads(session.path.read_text())
    assert [t["status"] for t in before["trials"]] == ["done", "done", "interrupted"]
    broken = before["trials"][2]
    assert "injected failure" in broken["reason"] and broken["outcome"] == "error"
    ticks = (session.folder / broken["run_dir"] / "ticks.jsonl").read_text().splitlines()
    assert len(ticks) > 40  # the partial recording is kept
    monkeypatch.undo()
    resumed = Session.resume(tmp_path, "short", "P02")
    run_auto(resumed, say=lambda _: None)
    after = json.loads(resumed.path.read_text())
    assert after["status"] == "complete"
    assert after["trials"][:3] == before["trials"]  # nothing recorded was changed
    assert after["trials"][3]["step"] == broken["step"] and after["trials"][3]["attempt"] == 2
    assert all((resumed.folder / t["run_dir"] / "meta.json").is_file() for t in after["trials"])


def test_a_killed_session_resumes_losing_only_the_trial_in_progress(tmp_path: Path) -> None:
    study = write_study(tmp_path, max_time=6.0)
    out = tmp_path / "rec"
    cmd = [
        sys.executable,
        str(ROOT / "main.py"),
        "pilot",
        "--study",
        str(study),
        "--participant",
        "P03",
        "--auto",
        "--out",
        str(out),
    ]
    session_file = out / "short" / "P03" / "session.json"
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    snapshot = None
    deadline = time.monotonic() + 60
    try:
        while time.monotonic() < deadline and proc.poll() is None:
            try:
                data = json.loads(session_file.read_text())
            except (FileNotFoundError, json.JSONDecodeError):
                data = None  # not written yet (a half-written file never appears: atomic)
            if data and len(data["trials"]) >= 3 and data["trials"][-1]["status"] == "running":
                os.kill(proc.pid, signal.SIGKILL)  # a power cut in the middle of trial 3
                break
            time.sleep(0.01)
    finally:
        proc.wait(timeout=30)
        err = proc.stderr.read().decode() if proc.stderr else ""
        if proc.stderr:
            proc.stderr.close()
    assert proc.returncode == -signal.SIGKILL, err
    snapshot = json.loads(session_file.read_text())
    assert snapshot["status"] == "in_progress"
    running = [t for t in snapshot["trials"] if t["status"] == "running"]
    resume = subprocess.run(
        cmd + ["--resume"], cwd=ROOT, capture_output=True, text=True, timeout=120
    )
    assert resume.returncode == 0, resume.stderr
    after = json.loads(session_file.read_text())
    assert after["status"] == "complete"
    n = len(snapshot["trials"])
    for old, new in zip(snapshot["trials"], after["trials"][:n], strict=True):
        if old["status"] == "running":
            assert new["status"] == "interrupted" and new["run_dir"] == old["run_dir"]
            assert (session_file.parent / old["run_dir"] / "meta.json").is_file()
        else:
            assert new == old
    assert len(running) == 1
    steps = {t["step"] for t in after["trials"] if t["status"] == "done"}
    assert steps == {s["index"] for s in after["plan"] if s["kind"] == "trial"}


def test_bad_names_and_files_exit_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = str(tmp_path / "rec")
    assert main(["pilot", "--participant", "../x", "--auto", "--out", out]) == 2
    assert "participant: '../x': expected 1-64 letters" in capsys.readouterr().err
    assert not (tmp_path / "x").exists() and not (tmp_path / "rec").exists()
    bad = tmp_path / "bad.toml"
    bad.write_text("[conditions.a]\nrobot = 'rrt'\n")
    assert main(["pilot", "--study", str(bad), "--participant", "P1", "--auto", "--out", out]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{bad}: conditions.a.robot: expected a robot name" in err
    assert main(["pilot", "--participant", "P1", "--resume", "--out", out]) == 2
    assert "no session to resume" in capsys.readouterr().err
