"""The pymunk world: actuator, wrist, stick constraint, outcomes and their precedence."""

from __future__ import annotations

import dataclasses
import math
import random

import pytest

from agents.diffdrive import settled_twist, wheel_speeds
from sandbox.world import World, WorldConfig
from scenes.loader import parse_scene
from scenes.model import SceneError

TICKS_PER_S = 60


def scene(
    obstacles=(),
    walls=(),
    ws_walls=False,
    robot=(0.0, 0.0, -math.pi / 2),
    yaw=0.0,
    goal=(4.0, 4.0),
    size=5.0,
    yaw_limits=None,
):
    """A square workspace of half-width `size` m with one start `s`."""
    return parse_scene(
        {
            "workspace": {"x": [-size, size], "y": [-size, size], "walls": ws_walls},
            "goal": {"xy": list(goal)},
            "obstacles": [dict(o) for o in obstacles],
            "walls": [dict(w) for w in walls],
            "starts": {"s": {"robot": list(robot), "wrist_yaw": yaw}},
            "robot": {"wrist_xy": [0.0, -0.40]}  # the geometry these cases were laid out for
            | ({"wrist_yaw_limits": list(yaw_limits)} if yaw_limits else {}),
        },
        "<test>",
        "test",
    )


def forward(w: World) -> float:
    """The base's true forward speed, m/s."""
    vx, vy = w.robot_v
    return vx * math.cos(w.robot_th) + vy * math.sin(w.robot_th)


def run(w: World, seconds: float, robot=(0.0, 0.0), person=None) -> None:
    """Step `w` for `seconds`; `person(w)` gives the person's command (default: stand)."""
    for _ in range(int(seconds * TICKS_PER_S)):
        vx, vy = person(w) if person else (0.0, 0.0)
        w.step(robot[0], robot[1], vx, vy)
        if w.outcome is not None:
            return


def tangent(speed: float):
    """A person walking around the wrist at `speed` m/s (CCW), across the stick."""

    def cmd(w: World) -> tuple[float, float]:
        (ax, ay), (bx, by) = w.wrist_end, w.hand_end
        n = math.hypot(bx - ax, by - ay)
        return -speed * (by - ay) / n, speed * (bx - ax) / n

    return cmd


def test_config_errors_name_the_field():
    with pytest.raises(ValueError, match="physics_hz.*multiple of tick_hz"):
        WorldConfig(physics_hz=100.0)
    with pytest.raises(ValueError, match="robot_mass.*positive"):
        WorldConfig(robot_mass=-1.0)
    with pytest.raises(ValueError, match="mocap_noise_xy.*>= 0"):
        WorldConfig(mocap_noise_xy=-0.1)
    with pytest.raises(ValueError, match="friction.*finite"):
        WorldConfig(friction=math.nan)
    assert WorldConfig(physics_hz=240.0).substeps == 4


def test_command_beyond_the_wheel_limit_settles_at_the_stretch_twist():
    assert wheel_speeds(0.3, 1.0) == pytest.approx((0.1423, 0.3), abs=1e-4)
    assert settled_twist(0.3, 1.0) == pytest.approx((0.2212, 0.5000), abs=1e-4)
    # a person who lets the stick carry them (their command is their own velocity)
    w = World(scene(), "s")
    run(w, 6.0, robot=(0.3, 1.0), person=lambda w: w.person_v)
    assert w.wheels == pytest.approx((0.1423, 0.3), abs=1e-4)
    assert forward(w) == pytest.approx(0.22, abs=0.01)
    assert w.robot_omega == pytest.approx(0.50, abs=0.02)


def test_each_wheel_ramps_at_its_acceleration():
    w = World(scene(), "s")
    run(w, 1.0, robot=(0.3, 0.0), person=lambda w: w.person_v)
    assert w.wheels == pytest.approx((0.12, 0.12), abs=1e-9)  # 0.12 m/s^2 for 1 s
    run(w, 2.0, robot=(0.3, 0.0), person=lambda w: w.person_v)
    assert w.wheels == (0.3, 0.3)
    assert forward(w) == pytest.approx(0.3, abs=0.005)


def test_wrist_turns_freely_then_stops_at_its_limit():
    w = World(scene(), "s")
    lo, hi = w.scene.wrist_yaw_limits
    assert (lo, hi) == pytest.approx((math.radians(-85.5), math.radians(256.5)))  # the Stretch
    base0 = (*w.robot_xy, w.robot_th)
    forces, yaws, events = [], [], []
    for _ in range(5 * TICKS_PER_S):  # walking around a robot that holds still
        w.step(0.0, 0.0, *tangent(0.5)(w))
        forces.append(w.hand_force)
        yaws.append(w.wrist_yaw)
        events += w.drain_events()
    assert yaws[-1] - yaws[0] > 2.0  # more than 110 degrees of swing
    assert max(forces) < 25.0  # only the pull that bends the walk into a circle: m v^2 / L
    assert math.dist(base0[:2], w.robot_xy) < 0.005 and abs(w.robot_th - base0[2]) < 0.005
    assert not events
    for _ in range(4 * TICKS_PER_S):  # keep walking into the upper stop
        w.step(0.0, 0.0, *tangent(0.5)(w))
        yaws.append(w.wrist_yaw)
        events += w.drain_events()
    assert hi - 0.01 < max(yaws) < hi + 0.01 and min(yaws) > lo - 0.01
    assert [e.kind for e in events] == ["wrist_limit"] and "upper" in events[0].cause
    assert w.outcome is None


def test_a_scene_sets_the_wrist_range():
    w = World(scene(yaw_limits=(-0.5, 1.0)), "s")  # another wrist: 86 degrees of travel
    yaws, events = [], []
    for _ in range(4 * TICKS_PER_S):
        w.step(0.0, 0.0, *tangent(0.5)(w))
        yaws.append(w.wrist_yaw)
        events += w.drain_events()
    assert 0.99 < max(yaws) < 1.01
    assert [e.kind for e in events] == ["wrist_limit"] and "upper" in events[0].cause
    with pytest.raises(SceneError, match="robot.wrist_yaw_limits"):
        scene(yaw_limits=(0.2, 1.0))  # 0, along the arm, must be within the range
    with pytest.raises(SceneError, match="wrist_yaw_limits"):
        scene(yaw=1.2, yaw_limits=(-0.5, 1.0))  # the start is outside the range


def test_at_a_wrist_stop_a_pull_across_the_stick_turns_the_robot():
    # the person behind the robot (the stick near the upper stop, pointing back) walks on with
    # it and pulls to their right; the robot is told to drive straight
    turns = {}
    for name, limits in (("stops", None), ("free", (-math.pi, 2.0 * math.pi))):
        w = World(scene(yaw=4.40, yaw_limits=limits), "s")
        th0 = w.robot_th
        for _ in range(3 * TICKS_PER_S):
            w.step(0.15, 0.0, -0.3, -0.15)
        turns[name] = math.degrees(w.robot_th - th0)
        if name == "stops":
            assert w.wrist_yaw == pytest.approx(w.scene.wrist_yaw_limits[1], abs=0.01)
    # at the stop the stick is rigid with the base: pulling its end to the right swings the
    # robot's nose to the left, like a trailer jackknifing; a free wrist just swings
    assert turns["stops"] > 15.0 and abs(turns["free"]) < 2.0, turns


def test_stick_holds_while_the_person_fights_the_robot():
    w = World(scene(size=20.0), "s")
    rnd = random.Random(3)
    worst_pin, worst_length, cmd = 0.0, 0.0, (0.0, 0.0)
    for n in range(20 * TICKS_PER_S):
        if n % 30 == 0:  # every half second a new direction at up to 1.2 m/s
            a, s = rnd.uniform(0.0, 2 * math.pi), rnd.uniform(0.6, 1.2)
            cmd = (s * math.cos(a), s * math.sin(a))
            robot = (rnd.uniform(0.0, 0.3), rnd.uniform(-1.0, 1.0))
        w.step(*robot, *cmd)
        c, s_ = math.cos(w.robot_th), math.sin(w.robot_th)
        wx, wy = w.wrist_xy
        anchor = (w.robot_xy[0] + c * wx - s_ * wy, w.robot_xy[1] + s_ * wx + c * wy)
        worst_pin = max(worst_pin, w.wrist_stretch, w.hand_stretch)
        worst_length = max(worst_length, abs(math.dist(anchor, w.person_xy) - 0.9144))
    assert w.outcome is None
    assert worst_pin < 0.005 and worst_length < 0.005  # m
    assert math.dist(w.wrist_end, w.hand_end) == pytest.approx(0.9144, abs=1e-9)


def _goal_gap(w: World, goal: tuple[float, float]) -> float:
    (ax, ay), (bx, by) = w.wrist_end, w.hand_end
    t = max(0.0, min(1.0, ((goal[0] - ax) * (bx - ax) + (goal[1] - ay) * (by - ay)) / 0.9144**2))
    return math.dist((ax + t * (bx - ax), ay + t * (by - ay)), goal)


def test_goal_when_the_robot_stops_after_the_stick_reached_the_goal_region():
    # robot faces -y, the stick hangs toward -x; it drives on until the stick is in the goal
    # region, then stops: the trial ends at the stop, the cause names the region and the stop
    w = World(scene(goal=(-0.5, -2.0)), "s")
    reached, t_reach = False, None
    for _ in range(20 * TICKS_PER_S):
        if not reached and _goal_gap(w, (-0.5, -2.0)) <= w.scene.goal_radius:
            reached, t_reach = True, w.t
        w.step(0.0 if reached else 0.3, 0.0, *w.person_v)
        if w.outcome is not None:
            break
    assert w.outcome is not None and w.outcome.kind == "goal"
    assert t_reach is not None and 5.0 < t_reach < 9.0  # ~1.75 m at up to 0.3 m/s
    assert t_reach + 0.5 < w.outcome.t < t_reach + 4.0  # the wheels ramp down first
    assert "goal region" in w.outcome.cause and "robot stopped" in w.outcome.cause
    events = [e for e in w.drain_events() if e.kind == "goal_region"]
    assert len(events) == 1 and abs(events[0].t - t_reach) < 0.05


def test_goal_when_the_team_carries_the_stick_through_the_region():
    w = World(scene(goal=(-0.5, -2.0)), "s")
    run(w, 30.0, robot=(0.3, 0.0), person=lambda w: w.person_v)  # never stops
    assert w.outcome is not None and w.outcome.kind == "goal"
    assert "carried it on out of the region" in w.outcome.cause
    assert _goal_gap(w, (-0.5, -2.0)) > w.scene.goal_radius


def test_after_the_goal_region_a_contact_ends_the_trial_as_a_success():
    # a box just past the goal: the stick reaches the region first, then touches the box
    box = {"kind": "box", "centre": [-0.46, -2.7], "size": [0.2, 0.2]}
    w = World(scene(goal=(-0.5, -2.05), obstacles=[box]), "s")
    run(w, 30.0, robot=(0.3, 0.0), person=lambda w: w.person_v)
    assert w.outcome is not None and w.outcome.kind == "goal"
    assert "touched obstacles[0]" in w.outcome.cause and "after the goal" in w.outcome.cause
    slow = World(scene(goal=(-0.5, -2.05), obstacles=[box]), "s", WorldConfig(goal_wait=0.5))
    run(slow, 30.0, robot=(0.3, 0.0), person=lambda w: w.person_v)
    assert slow.outcome is not None and "goal_wait" in slow.outcome.cause


def stand_and_walk_down(w: World) -> tuple[float, float]:
    return (0.0, -0.5)


@pytest.mark.parametrize(
    ("obstacle", "robot", "who"),
    [
        ({"kind": "box", "centre": [-0.46, -1.0], "size": [0.2, 0.2]}, (0.3, 0.0), "the stick"),
        ({"kind": "circle", "centre": [0.0, -1.0], "radius": 0.15}, (0.3, 0.0), "the robot"),
        (  # beyond the stick's reach, on the person's way as they swing it around the wrist
            {"kind": "polygon", "vertices": [[-1.45, -0.6], [-1.3, -0.6], [-1.38, -0.45]]},
            (0.0, 0.0),
            "the person",
        ),
    ],
)
def test_collision_names_who_touched_what(obstacle, robot, who):
    w = World(scene(obstacles=[obstacle]), "s")
    person = stand_and_walk_down if who == "the person" else (lambda w: w.person_v)
    run(w, 10.0, robot=robot, person=person)
    assert w.outcome is not None and w.outcome.kind == "collision"
    assert w.outcome.cause.startswith(f"{who} touched obstacles[0] ({obstacle['kind']}")
    assert 0.0 < w.outcome.t <= w.t


def test_walls_are_solid_and_a_collision():
    w = World(scene(walls=[{"a": [-2.0, -1.0], "b": [2.0, -1.0]}], goal=(1.0, 1.0)), "s")
    run(w, 10.0, robot=(0.3, 0.0), person=lambda w: w.person_v)
    assert w.outcome.kind == "collision" and "walls[0]" in w.outcome.cause
    w = World(scene(ws_walls=True, size=1.6, goal=(1.0, 1.0)), "s")
    run(w, 10.0, robot=(0.3, 0.0), person=lambda w: w.person_v)
    assert (
        w.outcome.kind == "collision"
        and "the robot touched the workspace wall at y = -1.6" in w.outcome.cause
    )


def test_out_of_bounds_when_the_stick_leaves_the_floor_area():
    w = World(scene(size=1.6, goal=(1.0, 1.0)), "s")
    run(w, 10.0, robot=(0.3, 0.0), person=lambda w: w.person_v)
    assert w.outcome.kind == "out_of_bounds" and "the stick's" in w.outcome.cause
    assert min(w.wrist_end[1], w.hand_end[1]) < -1.6


def test_dropped_when_a_weak_grasp_gives_way_in_a_tug():
    cfg = WorldConfig(grasp_max_force=40.0)  # the person's legs (120 N) beat this grip
    w = World(scene(size=20.0), "s", cfg)
    run(w, 5.0, robot=(0.3, 0.0), person=lambda w: (0.0, 1.2))  # walks away from the robot
    assert w.outcome is not None and w.outcome.kind == "dropped"
    assert "stretched" in w.outcome.cause and "drop_stretch 0.05 m" in w.outcome.cause
    # the default grasp holds, and the person, stronger than the wheels' grip, drags the robot
    w = World(scene(size=20.0), "s")
    run(w, 6.0, robot=(0.3, 0.0), person=lambda w: (0.0, 1.2))
    person6, robot6 = w.person_xy[1], w.robot_xy[1]
    run(w, 4.0, robot=(0.3, 0.0), person=lambda w: (0.0, 1.2))
    assert w.outcome is None and w.wrist_stretch < 0.005
    assert w.person_xy[1] > person6 + 3.0 and w.robot_xy[1] > robot6 + 3.0
    # at a steady drag the pull balances the wheels' grip, below the person's cap
    assert w.person_drive_force == pytest.approx(WorldConfig().robot_max_force, rel=0.05)
    assert w.person_drive_force < WorldConfig().person_max_force


def test_failure_wins_over_goal_in_the_same_tick():
    base = scene(obstacles=[{"kind": "circle", "centre": [0.0, -1.0], "radius": 0.1}])
    touching = dataclasses.replace(  # the obstacle overlaps the robot and the goal is all around
        base,
        obstacles=(dataclasses.replace(base.obstacles[0], centre=(0.0, -0.2)),),
        goal_radius=10.0,
    )
    w = World(touching, "s")
    w.step(0.0, 0.0, 0.0, 0.0)
    assert w.outcome.kind == "collision" and w.outcome.t <= w.t
    goal_only = dataclasses.replace(base, goal_radius=10.0)
    w = World(goal_only, "s")
    w.step(0.0, 0.0, 0.0, 0.0)
    assert w.outcome.kind == "goal" and w.outcome.t == pytest.approx(1 / 60)


def test_a_concave_polygon_keeps_its_notch():
    import pymunk

    from sandbox.world import obstacle_shapes
    from scenes.model import Obstacle

    ell = ((0, 0), (1, 0), (1, 0.3), (0.3, 0.3), (0.3, 1), (0, 1))
    space = pymunk.Space()
    shapes = obstacle_shapes(space.static_body, Obstacle("polygon", (0.3, 0.3), vertices=ell))
    space.add(*shapes)
    hit = space.point_query_nearest
    assert len(shapes) >= 2 and all(len(s.get_vertices()) >= 3 for s in shapes)
    assert hit((0.1, 0.9), 0.0, pymunk.ShapeFilter()) is not None  # in the L's upright
    assert hit((0.9, 0.1), 0.0, pymunk.ShapeFilter()) is not None  # in its foot
    assert hit((0.6, 0.6), 0.0, pymunk.ShapeFilter()) is None  # the notch stays free
