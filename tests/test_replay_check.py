"""`main.py check`: a recording re-simulated with its person replayed reproduces exactly; a
tampered recording is caught at the tick that was changed."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from agents.humans.replay import ReplayConfig, ReplayPerson, read_commands
from agents.recording import load_recording
from agents.spec import TrialSpec
from agents.types import Observation
from sandbox.cli import main
from sandbox.trial import build_trial


def record(out: Path, robot: str, human: str, seconds: float = 6.0, start: str = "behind") -> Path:
    spec = TrialSpec(robot=robot, human=human, start=start, seed=3, max_time=seconds, out=str(out))
    result = build_trial(spec).run()
    assert result.recording is not None
    return Path(result.recording)


def rewrite_tick(run_dir: Path, i: int, field: str, value: object) -> None:
    path = run_dir / "ticks.jsonl"
    rows = [json.loads(line) for line in path.read_text().splitlines()]
    rows[i][field] = value
    path.write_text("".join(json.dumps(r, separators=(",", ":")) + "\n" for r in rows))


@pytest.mark.parametrize(
    ("robot", "human"), [("straight", "population:2"), ("icmpc", "responsive")]
)
def test_a_recording_reproduces_tick_by_tick(recordings_dir: Path, capsys, robot, human) -> None:  # type: ignore[no-untyped-def]
    run_dir = record(recordings_dir, robot, human)
    assert main(["check", str(run_dir)]) == 0
    assert "reproduced" in capsys.readouterr().out


def test_a_tampered_robot_command_is_caught_at_its_tick(recordings_dir: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    run_dir = record(recordings_dir, "straight", "switcher:left")
    rewrite_tick(run_dir, 120, "u", [0.123, 0.0])
    assert main(["check", str(run_dir), "--json"]) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["reproduced"] is False
    assert out["tick"] == 120 and out["field"].startswith("u")


def test_a_tampered_person_command_shows_in_the_next_state(recordings_dir: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    run_dir = record(recordings_dir, "straight", "committed:left")
    h = json.loads((run_dir / "ticks.jsonl").read_text().splitlines()[200])["h"]
    rewrite_tick(run_dir, 200, "h", [h[0] + 0.5, h[1]])
    assert main(["check", str(run_dir)]) == 1
    text = capsys.readouterr().out
    assert "tick 201" in text and "obs[" in text


def test_replay_gives_the_recorded_commands(recordings_dir: Path) -> None:
    run_dir = record(recordings_dir, "straight", "hesitant:left", seconds=3.0)
    rec = load_recording(run_dir)
    person = ReplayPerson(ReplayConfig(str(run_dir)))
    t, cmds = read_commands(run_dir)
    assert len(cmds) == len(rec.t) - 1  # the terminal tick carries no command
    obs = [
        Observation.from_row(float(ti), list(row)) for ti, row in zip(rec.t, rec.obs, strict=True)
    ]
    got = [person.read(o) for o in obs[:-1]]
    assert [(c.vx, c.vy) for c in got] == cmds
    assert person.read(Observation.from_row(99.0, list(rec.obs[0]))).vx == 0.0  # past the end


def test_check_refuses_what_is_not_a_run_directory(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    assert main(["check", str(tmp_path)]) == 2
    assert "meta.json" in capsys.readouterr().err


def test_a_broken_or_empty_recording_is_one_line_for_check_replay_and_the_replayed_person(
    recordings_dir: Path,
    tmp_path: Path,
    capsys,  # type: ignore[no-untyped-def]
) -> None:
    run = record(recordings_dir, "straight", "committed:left", seconds=1.0)
    (run / "meta.json").write_text('{"format": 1, "scene": 5', encoding="utf-8")
    assert main(["check", str(run)]) == 2
    assert "meta.json: expected JSON" in capsys.readouterr().err
    empty = record(recordings_dir, "straight", "committed:left", seconds=1.0)
    (empty / "ticks.jsonl").write_text("", encoding="utf-8")
    assert main(["replay", str(empty), "--video", str(tmp_path / "x.gif")]) == 2
    assert "expected at least one tick" in capsys.readouterr().err
    rc = main(["rollout", "--human", f"replay:{empty}", "--out", str(tmp_path / "out")])
    assert rc == 2 and "at least one tick of the person's commands" in capsys.readouterr().err
    assert not (tmp_path / "x.gif").exists()


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda m: m.update(robot=5), "expected robot.spec, start, seed and loop as recorded"),
        (lambda m: m.pop("seed"), "expected robot.spec, start, seed and loop as recorded"),
        (lambda m: m["scene"].update(goal=5), "scene: expected a recorded scene"),
        (lambda m: m["scene"].update(obstacles=[{"kind": "box"}]), "scene: expected a recorded"),
    ],
)
def test_a_meta_json_of_another_shape_is_one_line_for_check_and_replay(
    recordings_dir: Path,
    tmp_path: Path,
    capsys,
    edit,
    message,  # type: ignore[no-untyped-def]
) -> None:
    run = record(recordings_dir, "straight", "committed:left", seconds=1.0)
    meta = json.loads((run / "meta.json").read_text())
    edit(meta)
    (run / "meta.json").write_text(json.dumps(meta))
    assert main(["check", str(run)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1 and message in err, err
    code = main(["replay", str(run), "--video", str(tmp_path / "x.gif"), "--fps", "1"])
    err = capsys.readouterr().err
    if "scene" in message:  # the replay needs the scene; the robot's spec is only a label there
        assert code == 2 and message in err and err.count("\n") == 1, err
    else:
        assert code == 0


def test_a_recording_made_before_the_robot_stop_ended_trials_reproduces(
    recordings_dir: Path, capsys
) -> None:  # type: ignore[no-untyped-def]
    # such a recording ended in the tick the stick reached the goal region, and its world
    # settings have no goal_wait: check re-simulates it by that rule (goal_wait = 0)
    spec = TrialSpec(
        robot="icmpc",
        human="committed:left",
        start="behind",
        seed=3,
        max_time=40.0,
        out=str(recordings_dir),
        overrides={"world": {"goal_wait": 0.0}},
    )
    result = build_trial(spec).run()
    assert result.outcome is not None and result.outcome.kind == "goal"
    assert result.outcome.cause.startswith("the stick came within")
    run_dir = Path(result.recording)
    rec = load_recording(run_dir)
    assert not [e for e in rec.events if e.kind == "goal_region"]
    now = build_trial(spec.but(out=None, overrides={})).run().outcome
    assert now is not None and now.kind == "goal" and now.t > result.outcome.t  # waits for the stop
    meta_path = run_dir / "meta.json"
    meta = json.loads(meta_path.read_text())
    del meta["world"]["goal_wait"]
    meta_path.write_text(json.dumps(meta))
    assert main(["check", str(run_dir)]) == 0
    assert "reproduced" in capsys.readouterr().out
