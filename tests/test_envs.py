"""The Gymnasium and PettingZoo environments: the APIs' own checkers, equivalence with `rollout`,
seeding, vector environments, recording and config errors."""

from __future__ import annotations

import json
import warnings
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
pytest.importorskip("pettingzoo")

import sandbox.envs as envs  # noqa: E402
from agents.registry import make_agent, make_human  # noqa: E402
from agents.runner import episode_rngs  # noqa: E402
from agents.spec import TrialSpec  # noqa: E402
from agents.types import Tick  # noqa: E402
from sandbox.trial import build_trial  # noqa: E402
from scenes.loader import load_scene  # noqa: E402

SHORT = {"max_time": 4.0}


def _row(tick: Tick) -> str:
    """A tick without the decision info (the env's robot reports none) and wall-clock events."""
    events = [asdict(e) for e in tick.events if e.kind != "plan_overrun"]
    row = {
        "i": tick.i,
        "obs": asdict(tick.obs),
        "u": asdict(tick.robot_cmd),
        "h": asdict(tick.human_cmd),
        "d": tick.decided,
        "truth": {k: list(v) if isinstance(v, tuple) else v for k, v in tick.truth.items()},
        "ev": events,
        "outcome": asdict(tick.outcome) if tick.outcome else None,
    }
    return json.dumps(row, sort_keys=True)


def _rollout_rows(spec: TrialSpec) -> list[str]:
    rows: list[str] = []

    class Keep:
        def open(self, meta: dict[str, Any]) -> None: ...
        def write(self, tick: Tick) -> None:
            rows.append(_row(tick))

        def close(self, outcome: Any) -> None: ...

    runner = build_trial(spec)
    runner.recorder = Keep()
    runner.run()
    return rows


def _env_rows(env: Any) -> list[str]:
    return [_row(t) for t in env.unwrapped.front.episode._tap.ticks]


@pytest.mark.parametrize("env_id", sorted(envs.ENV_IDS))
def test_check_env_passes_without_a_warning(env_id: str) -> None:
    from gymnasium.utils.env_checker import check_env

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = gym.make(env_id, config=SHORT)
        check_env(env.unwrapped)
        env.close()
    assert [str(w.message) for w in caught] == []


def test_registration_is_guarded() -> None:
    import importlib

    importlib.reload(envs)  # registering twice neither fails nor warns
    envs.register_envs()
    assert all(env_id in gym.registry for env_id in envs.ENV_IDS)


# pettingzoo.test imports PettingZoo's own classic games, which warn of their old creation API
@pytest.mark.filterwarnings("ignore:The old environment creation API:DeprecationWarning")
def test_pettingzoo_api_and_seed_tests_pass() -> None:
    from pettingzoo.test import parallel_api_test, parallel_seed_test

    parallel_api_test(envs.parallel_env(config={"max_time": 2.0}), num_cycles=100)
    parallel_seed_test(lambda: envs.parallel_env(config={"max_time": 2.0}), num_cycles=30)


def test_robot_env_driven_by_icmpc_gives_the_ticks_of_rollout() -> None:
    seed, config = 7, {"human": "committed:right", "start": "behind", "max_time": 6.0}
    spec = TrialSpec(robot="icmpc", human="committed:right", start="behind", seed=seed, out=None)
    expected = _rollout_rows(spec.but(max_time=6.0))
    env = gym.make("cotransport/Lab-v0", config=config)
    icmpc = make_agent("icmpc")
    icmpc.reset(load_scene("lab"), "behind", episode_rngs(seed)[1])
    env.reset(seed=seed)
    done = False
    while not done:
        obs = env.unwrapped.front.episode.runner.observation
        cmd = icmpc.act(obs).command
        _, _, terminated, truncated, info = env.step(np.array([cmd.v, cmd.omega]))
        done = terminated or truncated
    assert len(expected) > 300 and _env_rows(env) == expected
    assert info["outcome"] == "timeout" and truncated


def test_person_env_driven_by_a_simulated_person_gives_the_ticks_of_rollout() -> None:
    # a speed limit of 1 m/s makes the action's scaling (velocity / person_max_speed) exact;
    # the environment's person is the agent's action, with no helmet of their own, so the
    # rollout's person walks without one too (gait.enabled = false)
    world = {"person_max_speed": 1.0}
    seed = 3
    spec = TrialSpec(robot="vanilla", human="responsive", start="front", seed=seed, out=None)
    overrides = {"world": world, "gait": {"enabled": False}}
    expected = _rollout_rows(spec.but(max_time=5.0, overrides=overrides))
    config = {"robot": "vanilla", "start": "front", "max_time": 5.0, "world": world}
    env = gym.make("cotransport/LabPerson-v0", config={**config, "ticks_per_step": 1})
    person = make_human("responsive")
    person.reset(load_scene("lab"), "front", episode_rngs(seed)[0].spawn(3)[1])
    env.reset(seed=seed)
    done = False
    while not done:
        cmd = person.read(env.unwrapped.front.episode.runner.observation)
        _, _, terminated, truncated, _ = env.step(np.array([cmd.vx, cmd.vy]))
        done = terminated or truncated
    assert len(expected) > 250 and _env_rows(env) == expected


def _episode(env: Any, seed: int, steps: int) -> list[Any]:
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    out = [obs]
    for _ in range(steps):
        obs, reward, terminated, truncated, _ = env.step(env.action_space.sample())
        out.append((obs, reward))
        if terminated or truncated:
            break
    return out


def _same(a: Any, b: Any) -> bool:
    from gymnasium.utils.env_checker import data_equivalence

    return bool(data_equivalence(a, b, exact=True))


def test_same_seed_same_episode_and_another_seed_another() -> None:
    config = {**SHORT, "start": ["side", "behind", "front"]}
    a = _episode(gym.make("cotransport/Lab-v0", config=config), 5, 40)
    b = _episode(gym.make("cotransport/Lab-v0", config=config), 5, 40)
    c = _episode(gym.make("cotransport/Lab-v0", config=config), 6, 40)
    assert _same(a, b)
    assert not _same(a, c)


def test_vector_envs_of_four_run() -> None:
    for make in (gym.vector.SyncVectorEnv, gym.vector.AsyncVectorEnv):
        vec = make([lambda: gym.make("cotransport/Lab-v0", config=SHORT) for _ in range(4)])
        try:
            obs, _ = vec.reset(seed=1)
            assert obs["tf_map_robot"].shape == (4, 3)
            for _ in range(5):
                obs, reward, *_ = vec.step(vec.action_space.sample())
            assert reward.shape == (4,) and np.isfinite(reward).all()
        finally:
            vec.close()


def test_box_observation_is_the_flattened_observation() -> None:
    env = gym.make("cotransport/Corridor-v0", config={**SHORT, "observation": "box"})
    obs, _ = env.reset(seed=0)
    o = env.unwrapped.front.episode.runner.observation
    assert obs.shape == (14,) and obs in env.observation_space
    assert obs.tolist() == [o.t, *o.as_row()]


def test_reward_and_info_at_the_end_of_an_episode() -> None:
    env = gym.make(
        "cotransport/Lab-v0",
        config={"max_time": 1.0, "reward": {"timeout": -3.0, "progress": 0.0}, "belief": True},
    )
    env.reset(seed=0)
    total, done = 0.0, False
    while not done:
        _, reward, terminated, truncated, info = env.step(np.array([0.0, 0.0]))
        total += reward
        done = terminated or truncated
    assert truncated and not terminated and total == pytest.approx(-3.0)
    assert info["outcome"] == "timeout" and "1 s" in info["cause"]
    assert info["metrics"]["outcome"] == "timeout"
    assert info["belief"]["source"] == "observer" and len(info["belief"]["posterior"]) == 2


def test_reset_options_reconfigure() -> None:
    env = gym.make("cotransport/Lab-v0", config=SHORT)
    env.reset(seed=0)
    obs, _ = env.reset(seed=0, options={"config": {"scene": "corridor", "observation": "box"}})
    assert obs.shape == (14,) and env.unwrapped.settings.spec.scene == "corridor"


@pytest.mark.parametrize(
    ("config", "named"),
    [
        ({"max_tme": 5.0}, "max_tme"),
        ({"max_time": "long"}, "max_time"),
        ({"scene": "nowhere"}, "nowhere"),
        ({"start": "aside"}, "aside"),
        ({"icmpc": {"samples": "many"}}, "icmpc.samples"),
        ({"icmpx": {"samples": 10}}, "icmpx"),
        ({"reward": {"gaol": 1.0}}, "reward.gaol"),
        ({"human": "nobody"}, "nobody"),
        ({"robot": "icmpc"}, "robot"),
    ],
)
def test_bad_config_is_one_line_naming_the_key_and_writes_nothing(
    tmp_path: Path, config: dict[str, Any], named: str
) -> None:
    with pytest.raises(ValueError) as err:
        gym.make("cotransport/Lab-v0", config=config, record_dir=str(tmp_path / "runs"))
    message = str(err.value)
    assert named in message and "\n" not in message
    assert not (tmp_path / "runs").exists()


def test_recorded_person_env_episode_is_reproduced_by_check(tmp_path: Path) -> None:
    from sandbox.reproduce import compare_runs, resimulate

    env = gym.make("cotransport/LabPerson-v0", config=SHORT, record_dir=str(tmp_path))
    env.reset(seed=2)
    env.action_space.seed(2)
    done = False
    while not done:
        *_, terminated, truncated, info = env.step(env.action_space.sample())
        done = terminated or truncated
    env.close()
    run = Path(info["recording"])
    assert json.loads((run / "meta.json").read_text())["human"]["spec"] == "env"
    again = resimulate(run, tmp_path / "check")
    n, mismatch = compare_runs(run, again)
    assert mismatch is None and n == info["ticks"] + 1


def test_reset_mid_episode_records_it_as_aborted(tmp_path: Path) -> None:
    from agents.recording import load_recording

    env = gym.make("cotransport/Lab-v0", config=SHORT, record_dir=str(tmp_path))
    env.reset(seed=0)
    env.step(np.array([0.1, 0.0]))
    env.reset(seed=1)
    env.close()
    runs = sorted(p for p in tmp_path.iterdir() if p.is_dir())
    assert [load_recording(p).outcome.kind for p in runs] == ["aborted", "aborted"]


def test_rgb_array_draws_the_play_view() -> None:
    env = gym.make("cotransport/Lab-v0", config=SHORT, render_mode="rgb_array")
    env.reset(seed=0)
    first = env.render()
    for _ in range(10):
        env.step(np.array([0.3, 0.5]))
    later = env.render()
    assert first.shape == later.shape and first.shape[2] == 3 and first.dtype == np.uint8
    assert (first != later).any()  # the robot moved
    assert env.metadata["render_fps"] == pytest.approx(15.0)


def test_the_example_runs_as_it_is() -> None:
    import os
    import subprocess
    import sys

    root = Path(__file__).resolve().parents[1]
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy", "SDL_AUDIODRIVER": "dummy"}
    out = subprocess.run(
        [sys.executable, str(root / "examples" / "envs.py")],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
        check=True,
    ).stdout
    assert out.count("seed ") == 7 and "person as the agent" in out
