"""Run directories: a recording round-trips, is never overwritten, survives a crash mid-line,
and a damaged one gives a RecordingError naming the file and the line."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from agents.recording import RecordingError, RunRecorder, load_recording
from agents.types import (
    OBSERVATION_COLUMNS,
    Event,
    HumanCommand,
    Observation,
    Outcome,
    RobotCommand,
    Tick,
)


def make_ticks(n: int, seed: int = 0) -> list[Tick]:
    """`n` ticks with random observations and commands; the last one carries an outcome."""
    rng = np.random.default_rng(seed)
    ticks = []
    for i in range(n):
        row = rng.normal(size=len(OBSERVATION_COLUMNS)) * 3.0
        obs = Observation.from_row(i / 60, row.tolist())
        v, w = rng.uniform(0, 0.3), rng.uniform(-1, 1)
        decided = i % 4 == 0
        ticks.append(
            Tick(
                i=i,
                t=i / 60,
                obs=obs,
                robot_cmd=RobotCommand(float(v), float(w)),
                human_cmd=HumanCommand(float(rng.normal()), float(rng.normal())),
                decided=decided,
                info={
                    "entropy": float(rng.uniform()),
                    "belief": rng.uniform(size=2),
                    "rollouts": rng.normal(size=(100, 15, 2)),
                },
                truth={"stick": [float(x) for x in rng.normal(size=3)], "force": float(i)},
                events=(Event(i / 60, "contact", "stick-obstacle"),) if i == 3 else (),
                outcome=Outcome("goal", "the stick reached the goal", i / 60)
                if i == n - 1
                else None,
            )
        )
    return ticks


def record(root: Path, ticks: list[Tick], name: str = "run", close: bool = True) -> RunRecorder:
    rec = RunRecorder(root, name)
    rec.open({"scene": {"name": "lab"}, "seed": 7})
    for tick in ticks:
        rec.write(tick)
    if close:
        rec.close(ticks[-1].outcome)
    return rec


def test_round_trip(recordings_dir: Path) -> None:
    ticks = make_ticks(30)
    rec = record(recordings_dir, ticks)
    assert rec.path is not None
    got = load_recording(rec.path)
    assert got.meta["seed"] == 7 and got.meta["scene"] == {"name": "lab"}
    assert got.meta["outcome"] == {
        "kind": "goal",
        "cause": "the stick reached the goal",
        "t": ticks[-1].t,
        "success": True,
    }
    assert got.t.shape == (30,) and got.obs.shape == (30, len(OBSERVATION_COLUMNS))
    np.testing.assert_allclose(got.t, [t.t for t in ticks], atol=1e-9)
    np.testing.assert_allclose(got.obs, [t.obs.as_row() for t in ticks], atol=1e-6, rtol=0)
    # commands exactly: a replay must reproduce them bit for bit
    assert got.robot_cmd.tolist() == [[t.robot_cmd.v, t.robot_cmd.omega] for t in ticks]
    assert got.human_cmd.tolist() == [[t.human_cmd.vx, t.human_cmd.vy] for t in ticks]
    assert got.decided.tolist() == [t.decided for t in ticks]
    np.testing.assert_allclose(got.truth["stick"], [t.truth["stick"] for t in ticks], atol=1e-6)
    np.testing.assert_allclose(got.truth["force"], np.arange(30.0))
    decided = [t for t in ticks if t.decided]
    np.testing.assert_allclose(got.agent_t, [t.t for t in decided], atol=1e-9)
    np.testing.assert_allclose(got.agent["belief"], [t.info["belief"] for t in decided], atol=1e-6)
    assert "rollouts" not in got.agent  # large arrays only with debug=True
    assert got.events == [Event(pytest.approx(3 / 60), "contact", "stick-obstacle")]
    assert got.outcome == Outcome("goal", "the stick reached the goal", pytest.approx(29 / 60))
    np.testing.assert_allclose(
        got.column("human_x"), [t.obs.tf_map_human[0] for t in ticks], atol=1e-6
    )


def test_debug_keeps_large_arrays(recordings_dir: Path) -> None:
    rec = RunRecorder(recordings_dir, "dbg", debug=True)
    rec.open({})
    for tick in make_ticks(5):
        rec.write(tick)
    rec.close(None)
    got = load_recording(rec.path or "")
    assert got.agent["rollouts"].shape == (2, 100, 15, 2)


def test_non_finite_observations_load_as_nan(recordings_dir: Path) -> None:
    tick = make_ticks(1)[0]
    row = tick.obs.as_row()
    row[3] = math.nan
    bad = Tick(
        0,
        0.0,
        Observation.from_row(0.0, row),
        tick.robot_cmd,
        tick.human_cmd,
        True,
        {},
        {"x": math.inf},
    )
    rec = record(recordings_dir, [bad])
    got = load_recording(rec.path or "")
    assert math.isnan(got.obs[0, 3]) and math.isnan(got.truth["x"][0])
    assert np.isfinite(np.delete(got.obs[0], 3)).all()


def test_a_run_directory_is_never_overwritten(recordings_dir: Path) -> None:
    first = record(recordings_dir, make_ticks(3, seed=1), name="lab side")
    second = record(recordings_dir, make_ticks(4, seed=2), name="lab side")
    third = record(recordings_dir, make_ticks(5, seed=3), name="lab side")
    assert first.path == recordings_dir / "lab-side"
    assert second.path == recordings_dir / "lab-side_2"
    assert third.path == recordings_dir / "lab-side_3"
    assert [len(load_recording(r.path or "").t) for r in (first, second, third)] == [3, 4, 5]


def test_a_crash_mid_line_still_loads(recordings_dir: Path) -> None:
    rec = record(recordings_dir, make_ticks(10))
    assert rec.path is not None
    ticks = rec.path / "ticks.jsonl"
    text = ticks.read_text(encoding="utf-8")
    lines = text.splitlines(keepends=True)
    ticks.write_text("".join(lines[:6]) + lines[6][: len(lines[6]) // 2], encoding="utf-8")
    got = load_recording(rec.path)
    assert len(got.t) == 6 and got.outcome is None
    assert got.robot_cmd.shape == (6, 2)


def test_an_unclosed_recording_loads(recordings_dir: Path) -> None:
    rec = record(recordings_dir, make_ticks(4), close=False)
    rec.flush()  # what a periodic flush has written before a crash
    got = load_recording(rec.path or "")
    assert len(got.t) == 4 and "outcome" not in got.meta
    rec.close(None)


def test_a_recorder_dropped_without_close_leaves_every_tick(recordings_dir: Path) -> None:
    rec = record(recordings_dir, make_ticks(5), close=False)
    path = rec.path
    del rec  # never closed: a front end that forgot to, or a process ending
    got = load_recording(path or "")
    assert len(got.t) == 5 and "outcome" not in got.meta


def test_corrupt_middle_line_names_the_file_and_line(recordings_dir: Path) -> None:
    rec = record(recordings_dir, make_ticks(10))
    assert rec.path is not None
    ticks = rec.path / "ticks.jsonl"
    lines = ticks.read_text(encoding="utf-8").splitlines(keepends=True)
    lines[4] = lines[4][:20] + "\n"
    ticks.write_text("".join(lines), encoding="utf-8")
    with pytest.raises(RecordingError, match=rf"^{ticks}:5: expected a JSON object$"):
        load_recording(rec.path)
    lines[4] = json.dumps([1, 2, 3]) + "\n"
    ticks.write_text("".join(lines), encoding="utf-8")
    with pytest.raises(RecordingError, match=rf"^{ticks}:5: expected a tick object with"):
        load_recording(rec.path)


def test_corrupt_or_missing_files(recordings_dir: Path) -> None:
    rec = record(recordings_dir, make_ticks(3))
    assert rec.path is not None
    meta = rec.path / "meta.json"
    meta.write_text('{"format": 1,\n "seed": ', encoding="utf-8")
    with pytest.raises(RecordingError, match=rf"^{meta}: expected JSON \(.*line 2"):
        load_recording(rec.path)
    meta.write_text("[1, 2]", encoding="utf-8")
    with pytest.raises(RecordingError, match=rf"^{meta}: expected a JSON object$"):
        load_recording(rec.path)
    meta.write_text("{}", encoding="utf-8")
    (rec.path / "ticks.jsonl").unlink()
    with pytest.raises(RecordingError, match="ticks.jsonl: missing"):
        load_recording(rec.path)
    with pytest.raises(RecordingError, match="no meta.json"):
        load_recording(recordings_dir / "nothing-here")


def test_debug_only_info_entries_are_kept_only_by_a_debug_recorder(tmp_path):
    from agents.recording import RunRecorder, load_recording
    from agents.types import HumanCommand, Observation, RobotCommand, Tick

    obs = Observation(0.0, (0.0, 0.0, 0.0), (0.0, 0.0), 0.0, (1.0, 0.0, 0.0), (0.0, 0.0))
    info = {"entropy_bits": 0.5, "rollout_costs": (1.0, 2.0), "debug_keys": ("rollout_costs",)}
    tick = Tick(0, 0.0, obs, RobotCommand(), HumanCommand(), True, info, {})
    for debug in (False, True):
        rec = RunRecorder(tmp_path, f"run-{debug}", debug=debug)
        rec.open({})
        rec.write(tick)
        rec.close(None)
        agent = load_recording(rec.path).agent
        assert agent["entropy_bits"].tolist() == [0.5]
        assert ("rollout_costs" in agent) is debug
        assert "debug_keys" not in agent
