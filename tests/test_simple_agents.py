"""The stop and straight robots and the committed person, in the simulator."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from agents.baselines.simple import StopAgent, StraightAgent
from agents.config import ConfigError
from agents.geometry import stick_pose_scalar
from agents.humans.committed import CommittedConfig, CommittedHuman
from agents.registry import UnknownNameError, make_agent, make_human
from agents.runner import EpisodeRunner, LoopConfig
from agents.types import STOP, HumanCommand, Observation
from sandbox.sim_driver import SimDriver
from scenes.loader import load_scene, parse_scene

LAB = load_scene("lab")
SIDE = [1.3572, 1.6, -math.pi / 2]  # the lab's side start: robot on +x, person on -x
MIRROR = [-0.35, 1.6, -math.pi / 2]  # robot on -x, the stick across its base to the person


def lab_like(obstacles) -> object:
    """The lab's floor and goal with `obstacles`, the side start and its mirror image."""
    return parse_scene(
        {
            "workspace": {"x": [-0.86, 1.92], "y": [-2.85, 2.71]},
            "goal": {"xy": [0.5, -2.5]},
            "obstacles": obstacles,
            "starts": {
                "side": {"robot": SIDE, "wrist_yaw": 0.0},
                "mirror": {"robot": MIRROR, "wrist_yaw": math.pi},
            },
        },
        "<test>",
        "lab_like",
    )


class Keep:
    def open(self, meta):
        self.ticks = []

    def write(self, tick):
        self.ticks.append(tick)

    def close(self, outcome):
        pass


def run(scene, start, agent, person, seconds=40.0):
    keep = Keep()
    runner = EpisodeRunner(
        SimDriver(person), agent, scene, start, 0, loop=LoopConfig(max_time=seconds), recorder=keep
    )
    return runner.run(), keep.ticks


def crossing_x(ticks, key: str, y: float) -> float:
    """x of `truth[key]` when it first passes the line y (the team walks -y)."""
    for tick in ticks:
        if tick.truth[key][1] <= y:
            return tick.truth[key][0]
    raise AssertionError(f"{key} never reached y = {y}")


def test_registry_names_and_bad_variants():
    assert isinstance(make_agent("stop"), StopAgent)
    straight = make_agent("straight", {"straight": {"max_speed": "0.2"}})
    assert isinstance(straight, StraightAgent) and straight.config.max_speed == 0.2
    assert make_human("committed:right").side == "right"
    with pytest.raises(UnknownNameError, match="committed:left, committed:right, committed:random"):
        make_human("committed:up")
    with pytest.raises(UnknownNameError, match="committed:left"):
        make_human("committed")
    with pytest.raises(UnknownNameError, match="no variants"):
        make_agent("stop:fast")
    with pytest.raises(ConfigError, match=r"straight: max_speed: .*\[0, 0.3\] m/s"):
        make_agent("straight", {"straight": {"max_speed": "0.5"}})
    with pytest.raises(ConfigError, match="committed: preferred_speed: expected a positive"):
        make_human("committed:left", {"committed": {"preferred_speed": "-1"}})


def test_stop_never_moves_the_robot():
    result, ticks = run(LAB, "side", StopAgent(), CommittedHuman("left"), seconds=10.0)
    assert result.outcome.kind == "timeout"
    assert all(t.robot_cmd == STOP for t in ticks)
    start, end = ticks[0].truth["robot"], ticks[-1].truth["robot"]
    assert math.dist(start[:2], end[:2]) < 0.05  # the person can only swing the stick


@settings(max_examples=60, deadline=None)
@given(
    x=st.floats(-0.8, 1.9),
    y=st.floats(-2.8, 2.7),
    th=st.floats(-math.pi, math.pi),
    yaw=st.floats(-1.49, 4.47),
)
def test_straight_commands_stay_within_the_robot_limits(x, y, th, yaw):
    agent = StraightAgent()
    agent.reset(LAB, "side", np.random.default_rng(0))
    obs = Observation(0.0, (x, y, th), (0.1, 0.0), yaw, (0.0, 0.0, 0.0), (0.0, 0.0))
    cmd = agent.act(obs).command
    assert 0.0 <= cmd.v <= 0.3 and -1.0 <= cmd.omega <= 1.0


@pytest.mark.parametrize("start", ["side", "behind", "front"])
def test_straight_reaches_the_goal_without_obstacles(start):
    free = parse_scene(
        {
            "workspace": {"x": [-0.86, 1.92], "y": [-2.85, 2.71]},
            "goal": {"xy": [0.5, -2.5]},
            "starts": {
                s.name: {"robot": list(s.tf_map_robot), "wrist_yaw": s.wrist_yaw}
                for s in LAB.starts
            },
        },
        "<test>",
        "free",
    )
    result, _ = run(free, start, StraightAgent(), CommittedHuman("left"))
    assert result.outcome.kind == "goal", result.outcome
    assert result.outcome.t < 25.0  # about 4 m at up to 0.3 m/s


def test_committed_people_pass_on_their_side_with_the_straight_robot():
    scene = lab_like([{"kind": "circle", "centre": [0.5, -0.5], "radius": 0.1}])
    left, left_ticks = run(scene, "side", StraightAgent(), CommittedHuman("left"))
    right, right_ticks = run(scene, "mirror", StraightAgent(), CommittedHuman("right"))
    assert left.outcome.kind == "goal" and right.outcome.kind == "goal"
    assert crossing_x(left_ticks, "stick", -0.5) > 0.5 + 0.3  # left: the +x side
    assert crossing_x(right_ticks, "stick", -0.5) < 0.5 - 0.3  # right: the -x side
    for ticks in (left_ticks, right_ticks):  # a carrying walk, not a sprint
        speeds = [math.hypot(*t.truth["human_v"]) for t in ticks]
        assert 0.3 < float(np.mean(speeds)) < 0.9 and max(speeds) < 1.0


def test_a_committed_person_heads_for_their_side_even_when_the_robot_does_not_follow():
    scene = lab_like([{"kind": "circle", "centre": [0.5, -0.5], "radius": 0.1}])
    stubborn = CommittedHuman("right")  # never gives way (the default)
    result, ticks = run(scene, "side", StraightAgent(), stubborn)
    assert result.outcome.kind != "goal"  # the straight robot keeps its line
    closest = min(ticks, key=lambda t: math.dist(t.truth["human"][:2], (0.5, -0.5)))
    assert closest.truth["human"][0] < 0.5  # the person went to the -x side
    giving = CommittedHuman("right", CommittedConfig(give_way=1.0))  # gives way after 1 s
    result, _ = run(scene, "side", StraightAgent(), giving)
    assert giving.chosen == "left" and result.outcome.kind == "goal"


def test_random_draws_a_side_from_its_generator():
    sides = set()
    for seed in range(8):
        person = CommittedHuman("random")
        person.reset(LAB, "side", np.random.default_rng(seed))
        sides.add(person.chosen)
        again = CommittedHuman("random")
        again.reset(LAB, "side", np.random.default_rng(seed))
        assert again.chosen == person.chosen and again.waypoints == person.waypoints
    assert sides == {"left", "right"}


def test_the_walk_is_smooth_and_paced_by_the_stick():
    cfg = CommittedConfig()
    person = CommittedHuman("left", cfg)
    person.reset(LAB, "side", np.random.default_rng(0))
    st = LAB.start("side")
    sx, sy, phi = stick_pose_scalar(st.tf_map_robot, LAB.wrist_xy, st.wrist_yaw, LAB.stick_length)
    half = 0.5 * LAB.stick_length
    hand = (sx + half * math.sin(phi), sy - half * math.cos(phi), 0.0)
    ax, ay = math.sin(phi), -math.cos(phi)  # along the stick, from the wrist to the hand

    def obs(t):
        return Observation(t, st.tf_map_robot, (0.0, 0.0), st.wrist_yaw, hand, (0.0, 0.0))

    first = person.read(obs(0.0))
    assert first == HumanCommand(0.0, 0.0)  # no time has passed: no velocity change yet
    cmds = [person.read(obs(k / 60)) for k in range(1, 120)]
    steps = [math.hypot(b.vx - a.vx, b.vy - a.vy) for a, b in zip(cmds, cmds[1:], strict=False)]
    assert max(steps) <= cfg.max_accel / 60 + 1e-9
    # the robot stands still, so along the stick the person neither pushes nor pulls it; they
    # swing it round the wrist at their walking pace
    assert all(abs(c.vx * ax + c.vy * ay) < 1e-9 for c in cmds)
    assert math.hypot(cmds[-1].vx, cmds[-1].vy) > 0.5
