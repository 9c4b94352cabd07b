"""SimDriver: the Driver protocol, what the observation holds, noise, odometry, recordings."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from agents.humans.committed import CommittedHuman
from agents.protocols import Driver
from agents.recording import RunRecorder, load_recording
from agents.runner import EpisodeRunner
from agents.spec import TrialSpec
from agents.types import HumanCommand, Observation, RobotCommand
from sandbox.sim_driver import SimDriver
from sandbox.trial import build_trial
from sandbox.world import WorldConfig
from scenes.loader import load_scene

LAB = load_scene("lab")


class Walker:
    """A person who asks for one velocity and remembers what they saw."""

    name = "walker"

    def __init__(self, v: tuple[float, float] = (0.0, -0.3)) -> None:
        self.v, self.seen = v, []

    def reset(self, scene, start, rng) -> None:
        self.seen, self.rng = [], rng

    def read(self, obs: Observation) -> HumanCommand:
        self.seen.append(obs)
        return HumanCommand(*self.v)


def test_is_a_driver_and_starts_where_the_scene_says():
    driver = SimDriver(Walker())
    assert isinstance(driver, Driver) and driver.tick_hz == 60.0
    obs, info = driver.reset(LAB, "side", np.random.default_rng(0))
    assert obs.t == 0.0 and obs.tf_map_robot == pytest.approx(LAB.start("side").tf_map_robot)
    assert obs.wrist_yaw == pytest.approx(0.0) and obs.v_robot == (0.0, 0.0)
    assert obs.tf_map_human[:2] == pytest.approx((0.0428, 1.6), abs=1e-9)  # the stick's far end
    assert set(info) == {"truth", "events", "outcome", "human_cmd", "human_head"}
    assert info["outcome"] is None and info["human_head"] is None  # this person has no helmet
    truth = info["truth"]
    assert truth["stick"] == pytest.approx((0.5, 1.6, -math.pi / 2))
    assert truth["stick_ends"] == pytest.approx((0.9572, 1.6, 0.0428, 1.6))
    with pytest.raises(RuntimeError, match="before reset"):
        SimDriver(Walker()).step(RobotCommand())


def test_each_step_is_one_tick_and_the_person_reads_the_last_observation():
    person = Walker()
    driver = SimDriver(person)
    obs0, _ = driver.reset(LAB, "side", np.random.default_rng(0))
    obs1, info = driver.step(RobotCommand(0.3, 0.0))
    obs2, _ = driver.step(RobotCommand(0.3, 0.0))
    assert person.seen == [obs0, obs1]
    assert (obs1.t, obs2.t) == pytest.approx((1 / 60, 2 / 60))
    assert info["human_cmd"] == HumanCommand(0.0, -0.3)
    assert obs2.tf_map_robot[1] < obs0.tf_map_robot[1]  # the robot faces -y and set off
    assert obs2.tf_map_human == pytest.approx(info["truth"]["human"], abs=0.01)


def test_odometry_is_sampled_at_25_hz_and_held_with_its_age():
    driver = SimDriver(Walker())
    driver.reset(LAB, "side", np.random.default_rng(0))
    rows = [driver.step(RobotCommand(0.3, 0.0))[0] for _ in range(60)]
    changes = sum(1 for a, b in zip(rows, rows[1:], strict=False) if a.v_robot != b.v_robot)
    assert 23 <= changes <= 25  # one new sample per 1/25 s during a second of ramping
    assert max(o.odom_age for o in rows) < 1 / 25 + 1e-9
    fresh = [o for o in rows if o.odom_age == 0.0]
    assert len(fresh) == changes + 1 or len(fresh) == changes
    last = fresh[-1]
    assert last.v_robot[0] == pytest.approx(0.12 * last.t, abs=0.01)  # 0.12 m/s^2 ramp


def test_noise_is_off_by_default_and_drawn_from_its_own_generator():
    quiet, noisy = SimDriver(Walker()), SimDriver(Walker(), WorldConfig(mocap_noise_xy=0.01))
    q, _ = quiet.reset(LAB, "side", np.random.default_rng(5))
    n, info = noisy.reset(LAB, "side", np.random.default_rng(5))
    assert q.tf_map_robot == info["truth"]["robot"]
    errors = []
    for _ in range(120):
        n, info = noisy.step(RobotCommand(0.2, 0.0))
        errors.append(n.tf_map_robot[0] - info["truth"]["robot"][0])
    assert 0.005 < float(np.std(errors)) < 0.015
    # the person's generator does not depend on the noise settings
    assert quiet.human.rng.random() == noisy.human.rng.random()


def test_bad_commands_become_a_stop_and_an_event():
    driver = SimDriver(Walker((math.nan, 0.0)))
    driver.reset(LAB, "side", np.random.default_rng(0))
    obs, info = driver.step(RobotCommand(math.inf, 0.0))
    kinds = [e.kind for e in info["events"]]
    assert kinds == ["robot_cmd_nan", "human_cmd_nan"] and driver.world.wheels == (0.0, 0.0)


def test_a_recorded_trial_reads_back_and_stays_small(tmp_path):
    spec = TrialSpec(robot="stop", human="committed:left", max_time=10.0, out=str(tmp_path))
    result = build_trial(spec).run()
    assert result.outcome.kind == "timeout" and result.ticks == 600
    rec = load_recording(result.recording)
    assert rec.truth["stick"].shape == (601, 3) and rec.truth["grasp_force"].shape == (601, 2)
    assert rec.meta["world"]["grasp_max_force"] == WorldConfig().grasp_max_force
    ends = rec.truth["stick_ends"]
    assert np.allclose(np.hypot(ends[:, 0] - ends[:, 2], ends[:, 1] - ends[:, 3]), 0.9144)
    size = (rec.path / "ticks.jsonl").stat().st_size
    assert size * 6 < 3e6  # bytes per simulated minute


def test_the_fast_line_writer_matches_the_general_one(tmp_path):
    rows = []

    class Keep:
        def open(self, meta):
            pass

        def write(self, tick):
            rows.append(tick)

        def close(self, outcome):
            pass

    driver = SimDriver(CommittedHuman("left"), WorldConfig(mocap_noise_xy=0.003))
    from agents.baselines.simple import StraightAgent

    EpisodeRunner(driver, StraightAgent(), LAB, "side", 1, recorder=Keep()).run()
    rec = RunRecorder(tmp_path, "x")
    for tick in rows:
        fast = rec._fast_line(tick)
        assert fast is not None
        assert json.loads(fast) == json.loads(json.dumps(rec._row(tick), separators=(",", ":")))
