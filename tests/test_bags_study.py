"""A bag in the study's own layout, written here with rosbags the way their lab's nodes publish:
motion capture at 120 Hz with stamps on one clock and log times on another, headings flipped by
motion-capture jitter, each body in its own /tf message, and two trials with the runstop pressed
between them. It imports as two trials whose metrics are those of the trajectories written."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("rosbags")

from agents.geometry import tf_robot_obj  # noqa: E402
from agents.humans.replay import ReplayConfig, ReplayPerson  # noqa: E402
from agents.recording import load_recording  # noqa: E402
from sandbox.analysis import signals  # noqa: E402
from sandbox.analysis.metrics import trial_metrics  # noqa: E402
from sandbox.bags.layout import typestore  # noqa: E402
from sandbox.cli import main  # noqa: E402
from sandbox.replay import ReplayTrack  # noqa: E402
from scenes.loader import load_scene  # noqa: E402

STAMP0 = 1_700_000_000 * 10**9  # ns: the publishers' clock
LOG0 = STAMP0 + 3600 * 10**9 + 123_456_789  # ns: the recorder's clock, another origin
RELEASES = ((1.0, 13.0), (15.0, 27.0))  # s: (released, pressed) of the two trials
END = 29.0  # s
FLIPS = (200, 201, 1500, 2500)  # 120 Hz samples whose headings flip by pi (jitter)
SPEED = 0.25  # m/s, the team walks in -y while released


def _robot_y(t: float) -> float:
    """Base y (m) at time t: trial 1 walks from 1.5 for 12 s, trial 2 from 0.5 to the goal."""
    if t < RELEASES[1][0]:
        return 1.5 - SPEED * min(max(t - RELEASES[0][0], 0.0), RELEASES[0][1] - RELEASES[0][0])
    return 0.5 - SPEED * (min(t, RELEASES[1][1]) - RELEASES[1][0])


def _human_xy(t: float) -> tuple[float, float]:
    """The helmet: beside the stick's far end, swaying across the path at 0.5 Hz."""
    return 0.0428 + 0.05 * math.sin(math.pi * t), _robot_y(t) + 0.0214


class Study:
    """Builds the messages of the study's topics with the Humble typestore."""

    def __init__(self) -> None:
        self.ts = typestore()
        self.T = self.ts.types

    def header(self, ns: int, frame: str) -> Any:
        stamp = self.T["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)
        return self.T["std_msgs/msg/Header"](stamp=stamp, frame_id=frame)

    def tf(self, ns: int, parent: str, child: str, x: float, y: float, yaw: float) -> Any:
        T = self.T
        q = T["geometry_msgs/msg/Quaternion"](
            x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)
        )
        tr = T["geometry_msgs/msg/Transform"](
            translation=T["geometry_msgs/msg/Vector3"](x=x, y=y, z=0.0), rotation=q
        )
        one = T["geometry_msgs/msg/TransformStamped"](
            header=self.header(ns, parent), child_frame_id=child, transform=tr
        )
        return T["tf2_msgs/msg/TFMessage"](transforms=[one])

    def twist(self, ns: int, frame: str, vx: float, vy: float, wz: float) -> Any:
        T, V = self.T, self.T["geometry_msgs/msg/Vector3"]
        tw = T["geometry_msgs/msg/Twist"](
            linear=V(x=vx, y=vy, z=0.0), angular=V(x=0.0, y=0.0, z=wz)
        )
        return T["geometry_msgs/msg/TwistStamped"](header=self.header(ns, frame), twist=tw)

    def odom(self, ns: int, v: float) -> Any:
        T = self.T
        tw = self.twist(ns, "", v, 0.0, 0.0).twist
        pose = T["geometry_msgs/msg/Pose"](
            position=T["geometry_msgs/msg/Point"](x=0.0, y=0.0, z=0.0),
            orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
        )
        cov = np.zeros(36)
        return T["nav_msgs/msg/Odometry"](
            header=self.header(ns, "odom"),
            child_frame_id="base_link",
            pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=cov),
            twist=T["geometry_msgs/msg/TwistWithCovariance"](twist=tw, covariance=cov),
        )

    def pmf(self, p_left: float) -> Any:
        text = "\n".join(
            [
                "Prior:",
                "  p(LEFT  | state) = 0.500",
                "  p(RIGHT | state) = 0.500",
                "Action Likelihood: ...",
                "Posterior:",
                f"  p(LEFT  | state, actions) = {p_left:.3f}",
                f"  p(RIGHT | state, actions) = {1 - p_left:.3f}",
            ]
        )
        return self.T["std_msgs/msg/String"](data=text)


def _p_left(t: float) -> float:
    return round(min(0.999, 0.5 + 0.04 * t), 3)


def write_study_bag(path: Path, drop: tuple[str, str] | None = None) -> None:
    """The two-trial bag (see the module docstring); `drop` leaves one transform out."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    s, rng = Study(), np.random.default_rng(7)
    scene = load_scene("lab")
    obj = tf_robot_obj(np.asarray(scene.wrist_xy), 0.0, scene.stick_length)
    out: list[tuple[int, str, str, Any]] = []  # (log ns, topic, type, msg)

    def put(t: float, topic: str, msgtype: str, msg: Any, delay: float | None = None) -> None:
        lag = rng.uniform(0.0005, 0.004) if delay is None else delay
        out.append((LOG0 + int(round((t + lag) * 1e9)), topic, msgtype, msg))

    tf_type = "tf2_msgs/msg/TFMessage"
    for k in range(int(END * 120)):
        t, ns = k / 120, STAMP0 + round(k * 1e9 / 120)
        flip = math.pi if k in FLIPS else 0.0
        if drop != ("map", "base_link"):
            put(
                t,
                "/tf",
                tf_type,
                s.tf(ns, "map", "base_link", 1.2572, _robot_y(t), -math.pi / 2 + flip),
            )
        hx, hy = _human_xy(t)
        put(t, "/tf", tf_type, s.tf(ns, "map", "human_1", hx, hy, -math.pi / 2 - flip))
        put(
            t,
            "/human_1/twist",
            "geometry_msgs/msg/TwistStamped",
            s.twist(ns, "map", 0.05 * math.pi * math.cos(math.pi * t), 0.0, 0.0),
        )
        if k % 4 == 0:  # 30 Hz from the robot
            put(t, "/tf", tf_type, s.tf(ns, "base_link", "object_center", *obj.tolist()))
            put(t, "/odom", "nav_msgs/msg/Odometry", s.odom(ns, SPEED))
        if k % 8 == 0:  # 15 Hz: the controller
            put(
                t,
                "/stretch/cmd_vel",
                "geometry_msgs/msg/TwistStamped",
                s.twist(ns, "base_link", SPEED, 0.0, 0.0),
            )
            put(t, "/passing_strategy/pmf", "std_msgs/msg/String", s.pmf(_p_left(t)))
        if k % 12 == 0:  # 10 Hz, no header: placed by log time
            stopped = not any(a <= t < b for a, b in RELEASES)
            put(
                t,
                "/is_runstopped",
                "std_msgs/msg/Bool",
                s.T["std_msgs/msg/Bool"](data=stopped),
                0.0,
            )
    out.sort(key=lambda m: m[0])
    with Writer(path, version=8, storage_plugin=StoragePlugin.MCAP) as w:
        conns: dict[str, Any] = {}
        for log, topic, msgtype, msg in out:
            if topic not in conns:
                conns[topic] = w.add_connection(topic, msgtype, typestore=s.ts)
            w.write(conns[topic], log, s.ts.serialize_cdr(msg, msgtype))


@pytest.fixture(scope="module")
def study_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("study") / "rosbag2_2024_03_01-10_00_00"
    write_study_bag(path)
    return path


def test_a_study_bag_imports_as_its_trials_with_their_metrics(
    study_bag: Path, tmp_path: Path
) -> None:
    out = tmp_path / "rec"
    assert main(["import", str(study_bag), "--out", str(out)]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == ["rosbag2_2024_03_01-10_00_00_trial1", "rosbag2_2024_03_01-10_00_00_trial2"]
    for (released, pressed), name in zip(RELEASES, names, strict=True):
        rec = load_recording(out / name)
        imp = rec.meta["import"]
        assert rec.meta["robot"]["algorithm"] == "IC-MPC"
        assert rec.meta["start"] == ("side" if released == RELEASES[0][0] else "behind")  # nearest
        # ticks on the stamps' clock: 120 Hz from the release (the runstop placed by log time)
        t_bag = (imp["t0_ns"] - STAMP0) / 1e9 + rec.t  # s since the bag's first stamp
        assert abs(t_bag[0] - released) < 0.01
        assert abs(rec.t[-1] - (pressed - released)) < 0.02 and np.allclose(
            np.diff(rec.t), 1 / 120, atol=1e-6
        )
        assert abs(imp["stamp_minus_log_ns"] / 1e9 + 3600.123) < 0.01
        # the jitter is gone: the headings the bag flipped read back steady
        np.testing.assert_allclose(rec.column("robot_th"), -math.pi / 2, atol=1e-6)
        np.testing.assert_allclose(rec.column("human_th"), -math.pi / 2, atol=1e-6)
        assert imp["heading_jumps"]["map → base_link"] >= sum(
            1 for f in FLIPS if released * 120 <= f < pressed * 120
        )
        # the person's acceleration as the released analysis computes it from the helmet
        helmet = np.array([_human_xy(t) for t in t_bag])
        m = trial_metrics(rec)
        assert m["accel_mps2"] == pytest.approx(signals.mean_acceleration(rec.t, helmet), rel=1e-4)
        assert m["accel_mps2"] == pytest.approx(0.05 * math.pi**2 * 2 / math.pi, rel=0.05)
        # the belief from /passing_strategy/pmf, its entropy the curve analyse plots
        assert m["entropy_source"] == "agent"
        p = rec.agent["posterior"][:, 0]
        h = rec.agent["entropy_bits"]
        assert np.allclose(p, [_p_left(t) for t in t_bag[0] + rec.agent_t], atol=1e-6)
        np.testing.assert_allclose(h, -(p * np.log2(p) + (1 - p) * np.log2(1 - p)), atol=1e-6)
        # the person's commands are their measured velocity, marked as such
        assert "measured" in imp["sources"]["h"] and "world" in imp["missing"]
        assert rec.truth["runstop"].max() == 0
        # replay and the replay: person read it
        assert ReplayTrack(rec).tick(len(rec.t) // 2).obs.t == pytest.approx(rec.t[len(rec.t) // 2])
        person = ReplayPerson(ReplayConfig(str(out / name)))
        assert len(person.commands) == len(rec.t) - (rec.outcome is not None)
    first, second = (trial_metrics(load_recording(out / n)) for n in names)
    assert first["outcome"] == "aborted" and not first["success"]
    # trial 2 reaches the goal when the stick's centre line is within the lab's goal region,
    # 0.40 m of (0.5, -2.5)
    stick_y_at_goal = -2.5 + 0.40  # the stick lies across x = 0.5 at y = base y + 0.0214
    expected = (0.5 - (stick_y_at_goal - 0.0214)) / SPEED
    assert second["success"] and second["completion_time_s"] == pytest.approx(expected, abs=0.01)


def test_a_bag_without_the_base_is_refused_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = tmp_path / "nobase"
    write_study_bag(bag, drop=("map", "base_link"))
    assert main(["import", str(bag), "--out", str(tmp_path / "rec")]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "/tf has no map → base_link transform" in err
    assert not (tmp_path / "rec").exists()
