"""`--robot vrnn`: the VRNN agent in the lab, what it refuses, and how the command line finds
(or does not find) the authors' checkpoint. Tests that run the model skip without the data
in ../shared/data/vrnn/."""

from __future__ import annotations

import dataclasses
import json
import math
import pickle
import zipfile
from pathlib import Path

import numpy as np
import pytest

from agents.config import ConfigError
from agents.registry import make_agent
from agents.spec import TrialSpec
from agents.types import Observation
from agents.vrnn.agent import ENV_CHECKPOINT, VrnnAgent
from sandbox.cli import main
from sandbox.trial import build_trial
from scenes.loader import load_scene
from tests.vrnn_data import need, vrnn_overrides


@pytest.fixture(autouse=True)
def no_checkpoint_from_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(ENV_CHECKPOINT, raising=False)


def vrnn_agent(**settings: str) -> VrnnAgent:
    ov = vrnn_overrides()
    ov["vrnn"].update(settings)
    agent = make_agent("vrnn", ov)
    assert isinstance(agent, VrnnAgent)
    return agent


def test_a_lab_trial_plans_from_the_prediction_every_tick() -> None:
    spec = TrialSpec(
        robot="vrnn",
        human="committed:left",
        start="side",
        max_time=4.0,
        out=None,
        overrides=vrnn_overrides(),
    )
    run = build_trial(spec)
    run.reset()
    plans = 0
    while not run.done:
        tick = run.step()
        assert not any(e.kind in ("agent_error", "agent_nan") for e in tick.events)
        if not tick.decided:
            continue
        info = tick.info
        plans += 1
        assert info["prediction_xy"].shape == (90, 2) and info["candidates_xy"].shape == (16, 90, 2)
        assert info["candidate_scores"].shape == (16,)
        assert info["candidate_best"] == int(np.argmax(info["candidate_scores"]))
        assert np.array_equal(info["prediction_xy"], info["candidates_xy"][info["candidate_best"]])
        assert info["plan_xy"].shape == (15, 2) and info["target_xy"].shape == (15, 2)
        assert info["rollouts_xy"].shape == (30, 15, 2) and info["plan_ms"] > 0
        # the path starts at the stick (about 3 cm on) and steps about 3.3 cm per point
        stick = tick.truth["stick"]
        assert math.hypot(*(info["prediction_xy"][0] - np.asarray(stick[:2]))) < 0.15
        assert 0.0 <= tick.robot_cmd.v <= 0.3 and abs(tick.robot_cmd.omega) <= 1.0
    assert plans == 60
    moved = np.hypot(*(np.array(tick.obs.tf_map_robot[:2]) - (1.2572, 1.5786)))
    assert moved > 0.3  # the robot set off toward the goal


def test_the_same_seed_gives_the_same_trial() -> None:
    def commands(dtype: str) -> list[tuple[float, float]]:
        ov = vrnn_overrides()
        ov["vrnn"]["dtype"] = dtype
        run = build_trial(TrialSpec(robot="vrnn", max_time=1.5, out=None, seed=3, overrides=ov))
        run.reset()
        out = []
        while not run.done:
            t = run.step()
            out.append((t.robot_cmd.v, t.robot_cmd.omega))
        return out

    first = commands("float32")
    assert commands("float32") == first
    assert commands("float64") != first  # the precision is a real setting


def test_the_stop_rule_and_scenes_it_refuses() -> None:
    agent = vrnn_agent()
    lab = load_scene("lab")
    agent.reset(lab, "side", np.random.default_rng(0))
    at_goal = Observation(
        0.0, (0.5, -2.5, -math.pi / 2), (0.1, 0.0), 0.0, (0.0, 0.0, 0.0), (0.0, 0.0)
    )
    d = agent.act(at_goal)
    assert (d.command.v, d.command.omega) == (0.0, 0.0) and d.info["stopped"]
    agent.reset(load_scene("two_obstacles"), "side", np.random.default_rng(0))  # read as released
    for scene, message in (
        (load_scene("corridor"), "the VRNN knows the study's 2.78 x 5.56 m map"),
        (dataclasses.replace(lab, name="empty", obstacles=()), "scene 'empty' has none"),
    ):
        with pytest.raises(ConfigError, match=message) as err:
            agent.reset(scene, scene.start_names[0], np.random.default_rng(0))
        assert "\n" not in str(err.value)


def test_the_environment_variable_names_the_checkpoint(monkeypatch: pytest.MonkeyPatch) -> None:
    path = need("model.ckpt")
    monkeypatch.setenv(ENV_CHECKPOINT, str(path))
    agent = make_agent("vrnn", {})
    assert agent.config.checkpoint == str(path)  # type: ignore[attr-defined]  # recorded in meta
    monkeypatch.setenv(ENV_CHECKPOINT, "/no/such/model.ckpt")
    with pytest.raises(ConfigError, match=rf"/no/such/model.ckpt \(from \${ENV_CHECKPOINT}\)"):
        make_agent("vrnn", {})


def _one_line(capsys: pytest.CaptureFixture[str]) -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    return err


def test_without_the_checkpoint_nothing_starts(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "rec"
    for argv in (
        ["rollout", "--robot", "vrnn", "--out", str(out)],
        ["study", "--robots", "icmpc,vanilla,vrnn", "--participants", "1", "--out", str(out)],
        ["rollout", "--robot", "vrnn", "--set", "vrnn.dtype=float64", "--out", str(out)],
    ):
        assert main(argv) == 2
        err = _one_line(capsys)
        assert "vrnn.checkpoint: not set" in err
        assert "src/eleyng/table-carrying-ai/model.ckpt" in err and ENV_CHECKPOINT in err
        assert not out.exists() or not any(out.iterdir()), "nothing is written"


def test_vrnn_settings_are_checked_even_when_another_robot_runs(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    run = ["rollout", "--robot", "stop", "--max-time", "0.2", "--out", str(tmp_path)]
    assert main([*run, "--set", "vrnn.samples=50"]) == 0  # no checkpoint needed by this run
    capsys.readouterr()
    evil = tmp_path / "evil.ckpt"
    with zipfile.ZipFile(evil, "w") as z:
        z.writestr("archive/data.pkl", pickle.dumps({"state_dict": print}, protocol=4))
    for setting, message in (
        ("vrnn.samples=abc", "vrnn.samples: expected an integer, got 'abc'"),
        ("vrnn.dtype=float16", "vrnn: dtype: expected one of ('float32', 'float64')"),
        ("vrnn.horizon=31", "vrnn: horizon: expected an integer in 1..30"),
        ("vrnn.checkpoint=/no/such/model.ckpt", "/no/such/model.ckpt: no such file; download"),
        (f"vrnn.checkpoint={evil}", "refused: its pickle names builtins.print"),
    ):
        assert main([*run, "--set", setting]) == 2, setting
        assert message in _one_line(capsys)


def test_a_study_with_the_three_robots(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    ckpt = need("model.ckpt")
    out = tmp_path / "study"
    argv = [
        "study",
        "--robots",
        "icmpc,vanilla,vrnn",
        "--participants",
        "1",
        "--starts",
        "side",
        "--max-time",
        "3",
        "--jobs",
        "1",
        "--quiet",
        "--out",
        str(out),
        "--set",
        f"vrnn.checkpoint={ckpt}",
    ]
    assert main(argv) == 0
    summary = json.loads((out / "summary.json").read_text())
    text = json.dumps(summary)
    assert all(r in text for r in ("icmpc", "vanilla", "vrnn"))
    trials = sorted(p.name for p in (out / "trials").iterdir() if not p.name.startswith("_"))
    assert len(trials) == 3 and any("vrnn" in t for t in trials)
    meta = json.loads(
        (out / "trials" / next(t for t in trials if "vrnn" in t) / "meta.json").read_text()
    )
    assert meta["robot"]["config"]["checkpoint"] == str(ckpt)
    assert meta["robot"]["config"]["samples"] == 100 and meta["robot"]["config"]["horizon"] == 15


def test_the_app_draws_the_predicted_path() -> None:
    import pygame

    from agents.types import HumanCommand, RobotCommand, Tick
    from sandbox.ui.render import Overlays, View, WorldRenderer
    from sandbox.ui.theme import THEME, Fonts

    pygame.font.init()
    renderer = WorldRenderer(Fonts())
    scene = load_scene("lab")
    surf = pygame.Surface((600, 700))
    cam = renderer.fit(scene, (0, 0, 600, 700))
    pred = np.stack([np.full(90, 1.5), np.linspace(0.5, -2.0, 90)], axis=-1)
    info = {"prediction_xy": pred, "candidates_xy": np.stack([pred - (1.8, 0.0), pred])}
    obs = Observation(0.0, (1.0, 2.2, 0.0), (0.0, 0.0), 0.0, (0.1, 2.2, 0.0), (0.0, 0.0))
    tick = Tick(0, 0.0, obs, RobotCommand(), HumanCommand(), True, info, {})
    frames = {}
    for planner in (True, False):
        renderer.draw(surf, View(scene, Overlays(False, planner, None, False)), tick)
        frames[planner] = pygame.surfarray.array3d(surf).astype(int)
    x, y = (int(v) for v in cam.px(1.5, -1.0))  # the chosen path, dark and thick
    assert np.any(np.all(frames[True][x - 2 : x + 3, y] == THEME.stick_edge, axis=-1))
    assert not np.any(np.all(frames[False][x - 2 : x + 3, y] == THEME.stick_edge, axis=-1))
    x, y = (int(v) for v in cam.px(-0.3, -1.0))  # the other candidate, pale
    assert np.any(frames[True][x - 2 : x + 3, y] != frames[False][x - 2 : x + 3, y])
