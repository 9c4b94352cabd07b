"""Motion capture: a fake NatNet server on loopback feeding the pose source (velocities,
staleness, yaw-flip rejection), the source's logic on a virtual clock, and a tracked person
driving the simulator."""

from __future__ import annotations

import math
import time

import pytest

from agents.stretch.clock import MonotonicClock, VirtualClock
from agents.stretch.mocap import MocapConfig, MocapError, TrackedBodies, TrackedPerson, planar_pose
from agents.stretch.natnet import NatNetSource, parse_natnet_url
from agents.stretch.natnet_server import FakeNatNetServer

natnet = pytest.importorskip("natnet")

RATE = 120.0  # Hz


def yaw_quat_yup(yaw: float) -> tuple[float, float, float, float]:
    """Quaternion (x, y, z, w) of a turn by `yaw` about Motive's up axis (+y)."""
    return (0.0, math.sin(0.5 * yaw), 0.0, math.cos(0.5 * yaw))


def stream(
    server,
    frames: int,
    t0: float,
    robot_v=(0.3, -0.2),
    human_yaw=lambda t: 0.5 * t,
    valid=True,
    flip=(),
):
    """Send `frames` frames at RATE: the robot at constant map velocity, the person turning."""
    for k in range(frames):
        t = t0 + k / RATE
        # map (x, y) = (x, -z) for Motive's y-up frame
        robot = (1, (robot_v[0] * t, 0.3, -robot_v[1] * t), yaw_quat_yup(0.0), valid)
        yaw = human_yaw(t) + (math.pi if k in flip else 0.0)
        human = (2, (1.0, 1.7, -2.0), yaw_quat_yup(yaw), True)
        assert server.send_frame(t, [robot, human])
        time.sleep(1.0 / RATE)


def wait_for(predicate, timeout=2.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.01)
    return False


@pytest.mark.parametrize("version", [(3, 1, 0, 0), (4, 1, 0, 0)])
def test_natnet_stream_gives_velocities_ages_and_rejects_yaw_flips(version):
    with FakeNatNetServer({1: "robot", 2: "human"}, version=version) as server:
        source = NatNetSource(server.url, MocapConfig(ready_timeout=3.0), MonotonicClock())
        source.start()
        try:
            stream(server, 36, 0.0, flip=range(20, 24))  # the helmet is solved flipped 4 frames
            assert wait_for(lambda: (p := source.pose("human")) is not None and p.frames == 36)
            robot, human = source.pose("robot"), source.pose("human")
            assert robot is not None and human is not None
            assert (robot.vx, robot.vy) == (
                pytest.approx(0.3, abs=1e-4),
                pytest.approx(-0.2, abs=1e-4),
            )
            t_last = 35 / RATE
            assert robot.x == pytest.approx(0.3 * t_last, abs=1e-5)
            assert robot.y == pytest.approx(-0.2 * t_last, abs=1e-5)
            assert human.flips == 2  # flipped, then back
            assert human.yaw == pytest.approx(0.5 * 35 / RATE, abs=1e-4)
            assert (human.x, human.y) == (pytest.approx(1.0), pytest.approx(2.0))
            assert source.age("robot") < 0.2
            time.sleep(0.25)  # the stream stops: the data goes stale
            assert source.age("robot") > 0.2 and source.age("human") > 0.2
            # frames whose rigid body is not tracked do not refresh it
            stream(server, 6, 1.0, valid=False)
            assert wait_for(lambda: source.pose("human").frames == 42)
            assert source.age("robot") > 0.2 and source.age("human") < 0.2
        finally:
            source.close()


def test_natnet_missing_body_names_what_is_streamed():
    with FakeNatNetServer({1: "stretch", 2: "helmet"}) as server:
        source = NatNetSource(server.url, MocapConfig(ready_timeout=2.0), MonotonicClock())
        with pytest.raises(
            MocapError, match="rigid body 'robot' is not streamed; Motive streams stretch, helmet"
        ):
            source.start()


def test_natnet_without_a_server_fails_clearly():
    with FakeNatNetServer({1: "robot"}) as server:
        url = server.url
    source = NatNetSource(url, MocapConfig(ready_timeout=0.3), MonotonicClock())
    with pytest.raises(MocapError, match="no NatNet server answered within 0.3 s"):
        source.start()


def test_natnet_url_options():
    opts = parse_natnet_url("natnet://10.0.0.5?local=10.0.0.7")
    assert opts["server_ip_address"] == "10.0.0.5" and opts["use_multicast"]
    assert (opts["command_port"], opts["data_port"]) == (1510, 1511)
    with pytest.raises(MocapError, match="unknown option 'prot'"):
        parse_natnet_url("natnet://10.0.0.5?prot=1")
    with pytest.raises(MocapError, match="mode: expected multicast or unicast"):
        parse_natnet_url("natnet://10.0.0.5?mode=broadcast")


def test_windowed_velocity_is_a_tenth_of_a_second_finite_difference():
    clock = VirtualClock()
    src = TrackedBodies(clock, MocapConfig(velocity_window=0.1))
    for k in range(25):
        t = k / 100
        clock.sleep_until(t)
        x = 0.5 * t * t  # accelerating at 1 m/s^2
        src.ingest("h", t, x, 0.0, 0.0)
    p = src.pose("h")
    assert p is not None
    # (x(0.24) - x(0.14)) / 0.1 = velocity at the window's middle, 0.19 m/s
    assert p.vx == pytest.approx(0.19, abs=1e-9) and p.vy == 0.0
    assert not src.ingest("h", 0.2, 9.0, 9.0, 0.0)  # older than the last frame: dropped
    clock.sleep(0.3)
    assert src.age("h") == pytest.approx(0.3) and src.age("nobody") == math.inf


def test_yaw_flips_are_only_judged_between_close_frames():
    clock = VirtualClock()
    src = TrackedBodies(clock, MocapConfig(flip_max_gap=0.25))
    src.ingest("h", 0.0, 0.0, 0.0, 0.1)
    src.ingest("h", 0.01, 0.0, 0.0, 0.1 + math.pi - 0.2)  # a jump of pi - 0.2: a flip
    assert src.pose("h").yaw == pytest.approx(-0.1) and src.pose("h").flips == 1
    src.ingest("h", 0.02, 0.0, 0.0, 0.1 + math.pi)  # still flipped: corrected
    assert src.pose("h").yaw == pytest.approx(0.1)
    src.ingest("h", 0.03, 0.0, 0.0, 0.8 + math.pi)  # a genuine turn of 0.7 rad stays
    assert src.pose("h").yaw == pytest.approx(0.8) and src.pose("h").flips == 1
    src.ingest("h", 1.03, 0.0, 0.0, 0.8)  # a turn by pi during a 1 s gap is taken as motion
    assert src.pose("h").yaw == pytest.approx(0.8 - math.pi) and src.pose("h").flips == 1


def test_planar_pose_in_y_up_and_z_up_frames():
    q = (0.0, math.sin(0.25), 0.0, math.cos(0.25))  # 0.5 rad about +y
    x, y, yaw = planar_pose((1.0, 1.8, 2.0), q, MocapConfig(up_axis="y"))
    assert (x, y, yaw) == (pytest.approx(1.0), pytest.approx(-2.0), pytest.approx(0.5))
    qz = (0.0, 0.0, math.sin(0.25), math.cos(0.25))
    cfg = MocapConfig(up_axis="z", tf_map_mocap=(1.0, 0.0, math.pi / 2))
    x, y, yaw = planar_pose((1.0, 2.0, 1.8), qz, cfg)
    assert (x, y, yaw) == (
        pytest.approx(-1.0),
        pytest.approx(1.0),
        pytest.approx(0.5 + math.pi / 2),
    )


def test_a_tracked_person_drives_the_simulator():
    from agents.spec import TrialSpec
    from sandbox.trial import build_trial

    clock = VirtualClock()
    source = TrackedBodies(clock, MocapConfig())
    person = TrackedPerson(source, "human")
    runner = build_trial(TrialSpec(robot="stop", out=None, max_time=5.0), human=person)
    runner.reset()
    hx, hy = runner._obs.tf_map_human[:2]  # noqa: SLF001
    dt = 1.0 / runner.driver.tick_hz
    for i in range(60):  # the tracked person walks at 0.4 m/s toward the goal (-y) for 1 s
        clock.sleep(dt)
        source.ingest("human", clock.now(), hx, hy - 0.4 * i * dt, 0.0)
        runner.step()
    moved = hy - runner._obs.tf_map_human[1]  # noqa: SLF001
    assert 0.15 < moved < 0.45  # swinging the stick around the robot's wrist
    clock.sleep(0.5)  # the stream stops: the person stands still
    assert person.read(runner._obs).vx == 0.0  # noqa: SLF001


def test_a_tracked_person_from_the_registry():
    from agents.config import ConfigError
    from agents.registry import make_human

    person = make_human("tracked:natnet://127.0.0.1:1510?mode=unicast&local=127.0.0.1")
    assert isinstance(person, TrackedPerson) and person.body == "human"
    assert not person._started  # connects at the trial's reset  # noqa: SLF001
    with pytest.raises(ConfigError, match="expected tracked:natnet://SERVER"):
        make_human("tracked")
    with pytest.raises(ConfigError, match="mode: expected multicast or unicast"):
        make_human("tracked:natnet://10.0.0.5?mode=broadcast")
