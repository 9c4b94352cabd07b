"""The safety layer: bounds that keep curvature, and a zero command with a recorded cause on
every fault (stale data, geofence, agent failures, overruns, runstop, operator stop)."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from agents.config import ConfigError, apply_overrides
from agents.safety import SafetyConfig, SafetyLayer
from agents.types import STOP, Event, Observation, RobotCommand
from scenes.loader import load_scene

LAB = load_scene("lab")
SEP = 0.3153


def obs_at(t: float = 0.0, robot=(1.3572, 1.6, -math.pi / 2), yaw=0.0, **kw) -> Observation:
    return Observation(t, robot, (0.0, 0.0), yaw, (0.4, 1.6, -math.pi / 2), (0.0, 0.0), **kw)


def layer(tick_hz: float = 15.0, **cfg) -> SafetyLayer:
    s = SafetyLayer(SafetyConfig(**cfg))
    s.reset(LAB, tick_hz)
    return s


def loop(decided=True, plan_ms=None, events=(), period=1 / 15):
    return {
        "loop": {
            "decided": decided,
            "plan_ms": plan_ms,
            "events": tuple(events),
            "decision": {},
            "control_period": period,
        }
    }


def wheels(cmd: RobotCommand) -> tuple[float, float]:
    return cmd.v - 0.5 * SEP * cmd.omega, cmd.v + 0.5 * SEP * cmd.omega


def test_wheel_saturation_keeps_curvature():
    s = layer(accel_max=100.0, alpha_max=100.0)
    out, events = s.filter(obs_at(), RobotCommand(0.3, 1.0), loop())
    assert events == []
    assert out.omega / out.v == pytest.approx(1.0 / 0.3)
    assert max(abs(w) for w in wheels(out)) == pytest.approx(0.3)
    assert out.v == pytest.approx(0.3 * 0.3 / (0.3 + 0.5 * SEP))


def test_clamps_reverse_and_fast_turns():
    s = layer(accel_max=100.0, alpha_max=100.0)
    out, _ = s.filter(obs_at(), RobotCommand(-0.2, 3.0), loop())
    assert out == RobotCommand(0.0, 1.0)  # a turn in place at 1 rad/s needs 0.16 m/s per wheel
    assert s.stats["clamped"] == 1


def test_acceleration_is_limited_along_the_curvature():
    s = layer(tick_hz=15.0)
    out, _ = s.filter(obs_at(), RobotCommand(0.3, 0.2), loop())
    assert out.v == pytest.approx(0.3 / 15, rel=1e-9)
    assert out.omega / out.v == pytest.approx(0.2 / 0.3)
    v_prev = out.v
    for i in range(1, 40):
        out, _ = s.filter(obs_at(i / 15), RobotCommand(0.3, 0.2), loop())
        assert out.v - v_prev <= 0.3 / 15 + 1e-12
        v_prev = out.v
    k = 0.3 / (0.3 + 0.5 * SEP * 0.2)  # the outer wheel saturates: both scaled by k
    assert (out.v, out.omega) == (pytest.approx(0.3 * k), pytest.approx(0.2 * k))


def test_stale_motion_capture_stops_and_resumes_with_events():
    s = layer()
    s.filter(obs_at(0.0), RobotCommand(0.2, 0.0), loop())
    out, events = s.filter(obs_at(0.1, mocap_age=0.25), RobotCommand(0.2, 0.0), loop())
    assert out == STOP
    assert [e.kind for e in events] == ["safety_stop"] and events[0].cause.startswith("stale_mocap")
    out, events = s.filter(obs_at(0.2, mocap_age=0.3), RobotCommand(0.2, 0.0), loop())
    assert out == STOP and events == []  # one event per onset
    out, events = s.filter(obs_at(0.3), RobotCommand(0.2, 0.0), loop())
    assert [e.kind for e in events] == ["safety_resume"]
    assert out.v == pytest.approx(0.3 / 15)  # ramps up again from zero


def test_stale_odometry_stops():
    s = layer()
    out, events = s.filter(obs_at(odom_age=0.21), RobotCommand(0.1, 0.0), loop())
    assert out == STOP and events[0].cause.startswith("stale_odom")


def test_geofence_refuses_outward_motion_near_and_past_the_edge_but_lets_the_robot_back_in():
    s = layer()
    # the base 1 cm outside: heading further out is refused, heading back in passes
    out, events = s.filter(obs_at(robot=(-0.87, 0.0, math.pi)), RobotCommand(0.2, 0.0), loop())
    assert out == STOP and events[0].cause.startswith("geofence: base")
    assert "outside the workspace, moving further out" in events[0].cause
    out, events = s.filter(obs_at(robot=(-0.87, 0.0, 0.0)), RobotCommand(0.2, 0.0), loop())
    assert out != STOP and events[0].kind == "safety_resume"
    # the base 2 cm inside (allowed), its stick pointing into the workspace
    out, events = s.filter(obs_at(robot=(-0.84, 0.0, math.pi / 2)), RobotCommand(0.2, 0.0), loop())
    assert out != STOP and events == []
    # the stick along the edge, 2 cm inside (within the margin): driving out is refused ...
    out, events = s.filter(obs_at(robot=(-0.84, 0.0, math.pi)), RobotCommand(0.2, 0.0), loop())
    assert out == STOP and "stick" in s.active["geofence"] and "moving out" in s.active["geofence"]
    # ... but driving back in, or turning the stick away from the edge, is allowed (3 cm in:
    # the wrist sits 2 cm behind the base centre, so facing +x it must be inside too)
    out, events = s.filter(obs_at(robot=(-0.83, 0.0, 0.0)), RobotCommand(0.2, 0.0), loop())
    assert out != STOP and events[0].kind == "safety_resume"
    s.reset(LAB, 15.0)
    out, _ = s.filter(obs_at(robot=(-0.84, 0.0, math.pi)), RobotCommand(0.0, -0.5), loop())
    assert out != STOP
    # the base well inside, the stick's hand end past y_max: turning it further out is
    # refused, turning it back in passes
    s.reset(LAB, 15.0)
    out, _ = s.filter(obs_at(robot=(0.5, 2.2, 0.0), yaw=math.pi), RobotCommand(0.0, -0.5), loop())
    assert out == STOP and "hand end" in s.active["geofence"]
    out, _ = s.filter(obs_at(robot=(0.5, 2.2, 0.0), yaw=math.pi), RobotCommand(0.0, 0.5), loop())
    assert out != STOP


def test_at_the_edge_a_refused_drive_keeps_its_turn_when_turning_in_place_carries_nothing_out():
    s = layer()
    edge = (1.93, 0.0, -math.pi / 3)  # the base 1 cm past x_max, heading out; the stick inside
    out, events = s.filter(obs_at(robot=edge), RobotCommand(0.2, -0.5), loop())
    assert out.v == 0.0 and -0.5 <= out.omega < 0.0  # turning in place, under the turn-rate limit
    assert [e.kind for e in events] == ["geofence_turn"] and "base" in events[0].cause
    assert not s.active and s.stats["fence_turns"] == 1 and s.stats["stopped"] == 0
    out, events = s.filter(obs_at(1 / 15, robot=edge), RobotCommand(0.2, -0.5), loop())
    assert out.v == 0.0 and out.omega < 0.0 and events == []  # one event, when it starts
    # driving straight on has no turn to keep: a stop
    out, events = s.filter(obs_at(2 / 15, robot=edge), RobotCommand(0.2, 0.0), loop())
    assert out == STOP and events[0].cause.startswith("geofence: base")
    # the stick's hand end past y_max: a turn that swings it further out is no way out either
    s.reset(LAB, 15.0)
    out, _ = s.filter(obs_at(robot=(0.5, 2.2, 0.0), yaw=math.pi), RobotCommand(0.1, -0.5), loop())
    assert out == STOP and "hand end" in s.active["geofence"]
    # any other reason to stop wins: no turning while the motion capture is stale
    s.reset(LAB, 15.0)
    out, _ = s.filter(obs_at(robot=edge, mocap_age=0.5), RobotCommand(0.2, -0.5), loop())
    assert out == STOP and set(s.active) == {"stale_mocap", "geofence"}


def test_agent_error_and_nan_are_seen_and_held_until_the_next_plan():
    s = layer(tick_hz=60.0)
    err = Event(0.0, "agent_error", "RuntimeError: boom")
    out, events = s.filter(obs_at(), STOP, loop(events=[err]))
    assert out == STOP and events[0].cause == "agent_error: RuntimeError: boom"
    out, events = s.filter(obs_at(1 / 60), RobotCommand(0.2, 0.0), loop(decided=False))
    assert out == STOP and events == []
    out, events = s.filter(obs_at(2 / 60), RobotCommand(0.2, 0.0), loop(decided=True, plan_ms=1.0))
    assert out != STOP and events[0].kind == "safety_resume"
    out, events = s.filter(obs_at(3 / 60), RobotCommand(math.nan, 0.0), loop())
    assert out == STOP and events[0].cause.startswith("agent_nan")


def test_plan_overrun_is_recorded_in_sim_and_enforced_on_the_robot():
    sim = layer()
    out, events = sim.filter(obs_at(), RobotCommand(0.2, 0.0), loop(plan_ms=90.0))
    assert out != STOP and [e.kind for e in events] == ["plan_overrun"]
    robot = layer(overrun="enforce")
    out, events = robot.filter(obs_at(), RobotCommand(0.2, 0.0), loop(plan_ms=90.0))
    assert out == STOP
    assert [e.kind for e in events] == ["plan_overrun", "safety_stop"]
    assert events[1].cause.startswith("plan_overrun")
    out, _ = robot.filter(obs_at(1 / 15), RobotCommand(0.2, 0.0), loop(plan_ms=2.0))
    assert out != STOP


def test_operator_stop_latches_until_resume_and_runstop_stops():
    s = layer()
    s.request_stop("space bar")
    for i in range(3):
        out, events = s.filter(obs_at(i / 15), RobotCommand(0.2, 0.0), loop())
        assert out == STOP
    s.resume()
    out, _ = s.filter(obs_at(1.0), RobotCommand(0.2, 0.0), loop())
    assert out != STOP
    out, events = s.filter(obs_at(1.1), RobotCommand(0.2, 0.0), {**loop(), "runstop": True})
    assert out == STOP and events[0].cause.startswith("runstop")


def test_bad_config_values_name_the_field():
    with pytest.raises(ConfigError, match="safety: overrun: expected one of record"):
        apply_overrides(SafetyConfig(), {"overrun": "sometimes"}, "safety")
    with pytest.raises(ConfigError, match="safety.bogus: unknown setting"):
        apply_overrides(SafetyConfig(), {"bogus": "1"}, "safety")


@settings(max_examples=200, deadline=None)
@given(
    st.lists(
        st.tuples(st.floats(-5, 5, allow_nan=False), st.floats(-10, 10, allow_nan=False)),
        min_size=1,
        max_size=30,
    )
)
def test_every_command_stays_within_limits(cmds):
    s = layer(tick_hz=15.0)
    prev = STOP
    for i, (v, w) in enumerate(cmds):
        out, _ = s.filter(obs_at(i / 15), RobotCommand(v, w), loop())
        assert 0.0 <= out.v <= 0.3 + 1e-12 and abs(out.omega) <= 1.0 + 1e-12
        assert max(abs(x) for x in wheels(out)) <= 0.3 + 1e-9
        assert abs(out.v - prev.v) <= 0.3 / 15 + 1e-9
        assert abs(out.omega - prev.omega) <= 1.9 / 15 + 1e-9
        prev = out
