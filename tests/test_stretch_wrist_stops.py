"""The robot's wrist yaw stops against the scene's `robot.wrist_yaw_limits`: a robot calibrated
differently is refused before anything moves, with the values to set (and the Stretch model to
name when they are a known model's); an old stretch_body that does not report its limits runs
with a recorded note."""

from __future__ import annotations

import math

import pytest

from agents.registry import AGENTS
from agents.spec import TrialSpec
from agents.stretch.driver import StretchConfig, StretchError
from agents.stretch.session import build_robot_session
from agents.stretch.startup import wrist_yaw_stops
from scenes.loader import SCENE_DIR
from scenes.robots import wrist_yaw_stops as wrist_yaw_stops_of_zero

ROBOT = "icmpc" if "icmpc" in AGENTS else "straight"
ZERO_T_7175 = [-1.383779, 4.585963]  # rad, stretch_body's RE2 template with zero_t = 7175


def session(**kw):
    return build_robot_session(TrialSpec(driver="fake", robot=ROBOT, out=None, **kw))


def test_a_robot_with_other_wrist_stops_is_refused_before_it_moves_with_the_values_to_set():
    s = session(max_time=2.0)
    wrist = s.lab.robot.end_of_arm.get_joint("wrist_yaw")
    wrist.soft_motion_limits["hard"] = list(ZERO_T_7175)
    with pytest.raises(StretchError) as err:
        s.runner.run()
    message = str(err.value)
    assert "lab.toml: robot.wrist_yaw_limits: expected this robot's wrist yaw stops" in message
    assert "set robot.wrist_yaw_limits = [-1.383779, 4.585963]" in message
    assert "-79.3 to 262.8 deg" in message
    robot = s.lab.robot
    assert robot.stopped  # released
    assert all(left == right == 0.0 for _, left, right in robot.pushed)  # never driven
    assert abs(robot.lift.status["pos"] - 0.3) < 1e-9  # the lift never moved


def test_a_small_calibration_difference_is_accepted_and_the_tolerance_is_a_setting():
    s = session(max_time=1.0)
    wrist = s.lab.robot.end_of_arm.get_joint("wrist_yaw")
    lo, hi = s.runner.scene.wrist_yaw_limits
    wrist.soft_motion_limits["hard"] = [lo + 0.01, hi + 0.01]
    ticks = []
    assert s.runner.run(on_tick=ticks.append).outcome.kind == "timeout"
    # the recording keeps what the robot reported next to what the scene assumes
    (cause,) = [e.cause for e in ticks[0].events if e.kind == "wrist_stops"]
    assert cause == (
        "the robot's wrist yaw stops are -84.9 to 257.1 deg (the scene's -85.5 to 256.5 deg)"
    )
    wide = session(max_time=1.0, overrides={"stretch": {"wrist_stops_tolerance": 0.2}})
    wide.lab.robot.end_of_arm.get_joint("wrist_yaw").soft_motion_limits["hard"] = ZERO_T_7175
    assert wide.runner.run().outcome.kind == "timeout"
    with pytest.raises(ValueError, match="wrist_stops_tolerance: expected a positive number"):
        StretchConfig(wrist_stops_tolerance=0.0)


def test_a_stretch_body_without_limits_runs_and_the_recording_says_they_were_not_checked():
    s = session(max_time=1.0)
    del s.lab.robot.end_of_arm.get_joint("wrist_yaw").soft_motion_limits
    ticks = []
    s.runner.run(on_tick=ticks.append)
    assert "wrist_stops_unknown" in [e.kind for e in ticks[0].events]


class _Joint:
    def __init__(self, hard):
        self.soft_motion_limits = {"hard": hard}


def test_the_stops_are_read_through_the_yaw_sign_and_offset():
    assert wrist_yaw_stops(_Joint([-1.0, 4.0]), 1.0, 0.0) == (-1.0, 4.0)
    lo, hi = wrist_yaw_stops(_Joint([-4.0, 1.0]), -1.0, 0.5)
    assert math.isclose(lo, -0.5) and math.isclose(hi, 4.5)
    assert wrist_yaw_stops(_Joint([None, None]), 1.0, 0.0) is None
    assert wrist_yaw_stops(_Joint([float("nan"), 1.0]), 1.0, 0.0) is None
    assert wrist_yaw_stops(object(), 1.0, 0.0) is None


SE3_STOPS = wrist_yaw_stops_of_zero(7136)  # stretch_body's SE3 wrist yaw, nominal calibration


def _refusal(s) -> str:
    with pytest.raises(StretchError) as err:
        s.runner.run()
    assert s.lab.robot.stopped and abs(s.lab.robot.lift.status["pos"] - 0.3) < 1e-9
    return str(err.value)


def test_a_stretch_3_under_the_lab_scene_is_told_to_set_its_model():
    s = session(max_time=1.0)
    robot = s.lab.robot
    robot.robot_params["robot"]["model_name"] = "SE3"
    robot.end_of_arm.get_joint("wrist_yaw").soft_motion_limits["hard"] = list(SE3_STOPS)
    message = _refusal(s)
    assert (
        "got [-1.492257, 4.476770] rad; this is an SE3 (stretch_body's robot.model_name SE3): "
        'set robot.model = "SE3" (without robot.wrist_yaw_limits) or set '
        "robot.wrist_yaw_limits = [-1.408706, 4.561036] in the scene" in message
    )
    # without the model's name, the stops alone say which model they look like
    s = session(max_time=1.0)
    del s.lab.robot.robot_params
    s.lab.robot.end_of_arm.get_joint("wrist_yaw").soft_motion_limits["hard"] = list(SE3_STOPS)
    assert 'this looks like an SE3 (Stretch 3): set robot.model = "SE3"' in _refusal(s)


def test_a_stops_calibration_far_from_its_models_gets_only_the_values():
    s = session(max_time=1.0)  # an RE2 (the fake's model) calibrated at zero_t 7175
    s.lab.robot.end_of_arm.get_joint("wrist_yaw").soft_motion_limits["hard"] = ZERO_T_7175
    message = _refusal(s)
    assert "robot.model" not in message and "set robot.wrist_yaw_limits = [" in message


def test_the_lab_as_an_se3_scene_runs_on_a_stretch_3(tmp_path):
    text = (SCENE_DIR / "lab.toml").read_text(encoding="utf-8")
    text = text.replace('model = "RE2"', 'model = "SE3"')
    text = "\n".join(line for line in text.splitlines() if not line.startswith("wrist_yaw_limits"))
    path = tmp_path / "lab_se3.toml"
    path.write_text(text, encoding="utf-8")
    s = session(max_time=1.0, scene=str(path))
    s.lab.robot.robot_params["robot"]["model_name"] = "SE3"
    s.lab.robot.end_of_arm.get_joint("wrist_yaw").soft_motion_limits["hard"] = list(SE3_STOPS)
    ticks = []
    assert s.runner.run(on_tick=ticks.append).outcome.kind == "timeout"
    (cause,) = [e.cause for e in ticks[0].events if e.kind == "wrist_stops"]
    assert cause == (
        "the robot's wrist yaw stops are -80.7 to 261.3 deg (the scene's -80.7 to 261.3 deg)"
    )
