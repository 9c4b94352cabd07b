"""`main.py check` on a recording from every front end: each re-simulates tick by tick, or
check says in one line why it cannot. Wall-clock facts (plan overruns) never fail a check."""

from __future__ import annotations

import json
from pathlib import Path

import pygame
import pytest

from agents.spec import TrialSpec
from agents.stretch.session import build_robot_session
from sandbox.app import App, AppOptions
from sandbox.cli import main
from sandbox.pilot.run import run_auto
from sandbox.pilot.session import Session
from sandbox.pilot.study_file import parse_study
from sandbox.ui.tour import PAGES, Tour
from tests.short_study import short_study


def runs(root: Path) -> list[Path]:
    """Every run directory under `root`."""
    return sorted(p.parent for p in root.rglob("meta.json") if (p.parent / "ticks.jsonl").exists())


def check(run: Path, capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    capsys.readouterr()
    code = main(["check", str(run)])
    return code, capsys.readouterr().out


def assert_reproduces(root: Path, capsys: pytest.CaptureFixture[str], at_least: int = 1) -> None:
    found = runs(root)
    assert len(found) >= at_least, f"{len(found)} recordings under {root}"
    for run in found:
        code, out = check(run, capsys)
        assert code == 0, out
        assert out.startswith("reproduced: ")


def key(k: int, up: bool = False) -> None:
    pygame.event.post(pygame.event.Event(pygame.KEYUP if up else pygame.KEYDOWN, key=k, mod=0))


def play(app: App, n: int) -> None:
    for _ in range(n):
        assert app.frame()


def test_play_recordings_reproduce_with_and_without_tuning(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    app = App(AppOptions(TrialSpec(human="keyboard", out=str(tmp_path)), pace=False))
    try:
        play(app, 20)  # the trial waits: nothing is recorded
        assert runs(tmp_path) == []
        key(pygame.K_s)  # the first move starts it
        play(app, 40)
        key(pygame.K_s, up=True)
        key(pygame.K_d)
        play(app, 30)
        key(pygame.K_d, up=True)
        key(pygame.K_r)  # a new trial (the first is recorded as aborted here)
        play(app, 2)
        key(pygame.K_SPACE)
        play(app, 10)
        key(pygame.K_EQUALS)  # w_ent + 0.25, then fewer samples
        key(pygame.K_t)
        key(pygame.K_t)
        key(pygame.K_t)
        key(pygame.K_MINUS)
        play(app, 40)
    finally:
        app.close()  # the second trial ends as "window closed"
    first, second = runs(tmp_path)
    rows = [json.loads(line) for line in (second / "ticks.jsonl").read_text().splitlines()]
    assert any("tune_w_ent" in r.get("agent", {}) for r in rows)
    first_rows = (first / "ticks.jsonl").read_text()
    assert "tune_" not in first_rows  # untouched: nothing the plain agent does not record
    assert json.loads(first_rows.splitlines()[0])["h"] != [0.0, 0.0]  # it starts at the move
    assert_reproduces(tmp_path, capsys, 2)


def test_the_demo_comparison_page_records_both_robots_and_both_reproduce(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    page = next(i for i, p in enumerate(PAGES) if p.compare)
    tour = Tour()
    tour.index = page
    app = App(AppOptions(TrialSpec(human="keyboard", out=str(tmp_path)), pace=False), tour=tour)
    try:
        play(app, 5)
        assert app.twin is not None and app.live.waiting and app.twin.live.waiting
        key(pygame.K_SPACE)
        play(app, 90)
        assert app.live.tick is not None and app.twin.live.tick is not None
        assert app.live.tick.i == app.twin.live.tick.i  # stepped together
    finally:
        app.close()
    found = runs(tmp_path)
    robots = sorted(json.loads((r / "meta.json").read_text())["robot"]["spec"] for r in found)
    assert robots == ["icmpc", "vanilla"]
    assert_reproduces(tmp_path, capsys, 2)


def test_rollout_batch_study_and_pilot_recordings_reproduce(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["rollout", "--max-time", "2", "--out", str(tmp_path / "one")]) == 0
    argv = ["rollout", "--trials", "2", "--jobs", "1", "--max-time", "2"]
    assert main([*argv, "--out", str(tmp_path / "batch")]) == 0
    study = ["study", "--participants", "1", "--starts", "side", "--max-time", "2", "--quiet"]
    assert main([*study, "--jobs", "1", "--out", str(tmp_path / "study")]) == 0
    pilot = parse_study(short_study(2.0), "studies/short.toml", "short")
    run_auto(Session.create(tmp_path / "pilot", pilot, "P01", auto=True), say=lambda _: None)
    for folder, n in (("one", 1), ("batch", 2), ("study", 2), ("pilot", 3)):
        assert_reproduces(tmp_path / folder, capsys, n)


def test_plan_overruns_are_given_again_and_never_fail_a_check(
    recordings_dir: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # a deadline no plan meets: every plan is recorded as an overrun, on this machine's clock
    argv = ["rollout", "--set", "safety.deadline_ms=0.0001", "--max-time", "1"]
    assert main([*argv, "--out", str(recordings_dir)]) == 0
    (run,) = runs(recordings_dir)
    text = (run / "ticks.jsonl").read_text()
    assert text.count("plan_overrun") >= 10
    code, out = check(run, capsys)
    assert code == 0, out


def test_the_simulator_refuses_enforced_deadlines(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["rollout", "--set", "safety.overrun=enforce", "--no-record"]) == 2
    assert "safety.overrun: expected record or ignore in the simulator" in capsys.readouterr().err


@pytest.mark.parametrize("inject", [(), ("slow_plan@1",)])
def test_fake_robot_recordings_reproduce(
    recordings_dir: Path, capsys: pytest.CaptureFixture[str], inject: tuple[str, ...]
) -> None:
    spec = TrialSpec(driver="fake", max_time=3.0, out=str(recordings_dir), inject=inject)
    result = build_robot_session(spec).runner.run()
    assert result.recording is not None
    meta = json.loads((Path(result.recording) / "meta.json").read_text())
    assert meta["kind"] == "robot" and meta["driver"]["kind"] == "fake"
    if inject:  # the slow plan was enforced: the robot stopped until the next plan
        assert "plan_overrun" in (Path(result.recording) / "ticks.jsonl").read_text()
    code, out = check(Path(result.recording), capsys)
    assert code == 0, out


def test_a_real_robot_recording_says_why_it_is_not_re_simulated(
    recordings_dir: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    spec = TrialSpec(driver="fake", max_time=0.5, out=str(recordings_dir))
    run = Path(str(build_robot_session(spec).runner.run().recording))
    meta = json.loads((run / "meta.json").read_text())
    meta["driver"]["kind"] = "stretch"  # as the real robot writes it
    (run / "meta.json").write_text(json.dumps(meta))
    code, out = check(run, capsys)
    assert code == 3
    assert out.splitlines() == [
        f"not re-simulated: recorded on a real robot: nothing to re-simulate ({run})"
    ]
