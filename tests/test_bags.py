"""ROS 2 bags of simulated runs: the layout rosbags' own reader sees, the round trip back to a
run directory (metrics, replay, the replay: person), `--all`, and every bad input (one line,
exit 2, nothing written)."""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rosbags")

from agents.humans.replay import ReplayConfig, ReplayPerson  # noqa: E402
from agents.recording import load_recording  # noqa: E402
from agents.spec import TrialSpec  # noqa: E402
from sandbox.analysis.metrics import entropy, trial_metrics  # noqa: E402
from sandbox.analysis.recorded import stick_poses  # noqa: E402
from sandbox.bags import INSTALL_HINT, BagError, layout  # noqa: E402
from sandbox.bags.export import export_runs  # noqa: E402
from sandbox.bags.importer import import_bag  # noqa: E402
from sandbox.cli import main  # noqa: E402
from sandbox.replay import ReplayTrack  # noqa: E402
from sandbox.trial import build_trial  # noqa: E402
from scenes.recorded import scene_from_record  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A simulated IC-MPC trial, recorded with --debug (rollouts kept)."""
    out = tmp_path_factory.mktemp("runs")
    spec = TrialSpec(
        robot="icmpc",
        human="committed:left",
        seed=3,
        max_time=40.0,
        out=str(out),
        debug=True,
        name="sim",
        overrides={"icmpc": {"show_rollouts": 5}},
    )
    result = build_trial(spec).run()
    assert result.outcome.kind == "goal"
    return Path(result.recording or "")


@pytest.fixture(scope="module")
def bags(run_dir: Path, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The run exported once in each storage."""
    out = tmp_path_factory.mktemp("bags")
    return {s: export_runs(run_dir, out / s, s)[0] for s in ("mcap", "sqlite3")}


def _one_line_error(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and "\n" not in err and "Traceback" not in err
    return err


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_an_exported_bag_opens_with_rosbags_in_the_studys_layout(
    run_dir: Path, bags: dict[str, Path], storage: str
) -> None:
    from rosbags.highlevel import AnyReader

    bag = bags[storage]
    assert (bag / "metadata.yaml").is_file() and list(
        bag.glob(f"*.{'db3' if storage == 'sqlite3' else 'mcap'}")
    )
    frames, tf_pairs, n_ticks = set(), set(), len(load_recording(run_dir).t)
    with AnyReader([bag]) as r:
        topics = {t: (i.msgtype, i.msgcount) for t, i in r.topics.items()}
        wanted = [
            c
            for c in r.connections
            if c.topic not in ("/cotransport/agent",)
            and not c.topic.startswith("/cotransport/rollouts")
        ]
        for conn, _, raw in r.messages(wanted):
            msg = r.deserialize(raw, conn.msgtype)
            if conn.topic == "/tf":
                tf_pairs |= {(x.header.frame_id, x.child_frame_id) for x in msg.transforms}
                assert all(
                    x.transform.rotation.x == x.transform.rotation.y == 0.0 for x in msg.transforms
                )
            elif hasattr(msg, "header"):
                frames.add(msg.header.frame_id)
            if conn.topic == "/cotransport/scene":
                frames |= {m.header.frame_id for m in msg.markers}
    assert {t: v[0] for t, v in topics.items()} == {
        "/tf": "tf2_msgs/msg/TFMessage",
        "/stretch/cmd_vel": "geometry_msgs/msg/TwistStamped",
        "/odom": "nav_msgs/msg/Odometry",
        "/human_1/twist": "geometry_msgs/msg/TwistStamped",
        "/is_runstopped": "std_msgs/msg/Bool",
        "/passing_strategy/pmf": "std_msgs/msg/String",
        "/joint_states": "sensor_msgs/msg/JointState",
        "/cotransport/human_cmd": "geometry_msgs/msg/TwistStamped",
        "/cotransport/posterior": "std_msgs/msg/Float64MultiArray",
        "/cotransport/entropy": "std_msgs/msg/Float64",
        "/cotransport/plan": "nav_msgs/msg/Path",
        **{f"/cotransport/rollouts/{k}": "nav_msgs/msg/Path" for k in range(5)},
        "/cotransport/agent": "std_msgs/msg/String",
        "/cotransport/events": "rcl_interfaces/msg/Log",
        "/cotransport/outcome": "std_msgs/msg/String",
        "/cotransport/meta": "std_msgs/msg/String",
        "/cotransport/scene": "visualization_msgs/msg/MarkerArray",
        "/cotransport/stick": "visualization_msgs/msg/Marker",
    }
    assert tf_pairs == {("map", "base_link"), ("map", "human_1"), ("base_link", "object_center")}
    assert frames == {"map", "base_link", "human_1", "object_center"}
    assert topics["/tf"][1] == topics["/stretch/cmd_vel"][1] == n_ticks


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_the_round_trip_keeps_the_metrics(
    run_dir: Path, bags: dict[str, Path], tmp_path: Path, storage: str
) -> None:
    (back,) = import_bag(bags[storage], tmp_path / "recordings")
    a, b = load_recording(run_dir), load_recording(back)
    ma, mb = trial_metrics(a), trial_metrics(b)
    assert mb["success"] is ma["success"] is True
    assert mb["completion_time_s"] == ma["completion_time_s"]
    assert mb["accel_mps2"] == pytest.approx(ma["accel_mps2"], rel=1e-9)
    scene = scene_from_record(a.meta)
    (sa, ta, ha), (sb, tb, hb) = (entropy(r, scene, stick_poses(r, scene)) for r in (a, b))
    assert sa == sb == "agent" and np.array_equal(ta, tb) and np.array_equal(ha, hb)
    # the run itself: ticks, commands, decisions, events, outcome; ages to the recorder's 1e-6
    assert np.array_equal(a.t, b.t) and np.array_equal(a.decided, b.decided)
    assert np.array_equal(a.robot_cmd, b.robot_cmd) and np.array_equal(a.human_cmd, b.human_cmd)
    np.testing.assert_allclose(b.obs, a.obs, rtol=0, atol=1.5e-6)
    assert b.events == a.events and b.outcome == a.outcome
    assert np.allclose(a.agent["rollouts_xy"], b.agent["rollouts_xy"])
    assert b.meta["import"]["sources"]["h"] == "/cotransport/human_cmd"
    assert "grasp_force" not in b.truth  # not in a bag: missing, not invented
    # replay and the replay: person read it like the original
    assert ReplayTrack(b).n == len(a.t)
    pa, pb = ReplayPerson(ReplayConfig(str(run_dir))), ReplayPerson(ReplayConfig(str(back)))
    assert np.array_equal(pa.times, pb.times) and pa.commands == pb.commands


def test_export_all_writes_every_trial_of_a_folder(tmp_path: Path) -> None:
    study = tmp_path / "study"
    for sub, seed in (("P01", 0), ("P02", 1)):
        spec = TrialSpec(robot="stop", max_time=1.0, seed=seed, out=str(study / sub), name="t")
        build_trial(spec).run()
    assert main(["export", str(study), "--to", "bag", "--all", "--out", str(tmp_path / "b")]) == 0
    bags = sorted(p.relative_to(tmp_path / "b").as_posix() for p in (tmp_path / "b").glob("*/*"))
    assert bags == ["P01/t", "P02/t"]
    assert not [p for p in (tmp_path / "b").iterdir() if p.name.startswith(".")]
    # not the study's IC-MPC: no /passing_strategy/pmf, which is how the study tells them apart
    text = (tmp_path / "b" / "P01" / "t" / "metadata.yaml").read_text()
    assert "/passing_strategy/pmf" not in text and "/stretch/cmd_vel" in text


def test_bad_inputs_are_one_line_exit_2_and_write_nothing(
    run_dir: Path, bags: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    err = _one_line_error(capsys, ["import", str(run_dir), "--out", str(out)])
    assert "not a ROS 2 bag" in err and not out.exists()
    err = _one_line_error(capsys, ["import", str(tmp_path / "nothing"), "--out", str(out)])
    assert "no such bag" in err and not out.exists()
    bag = bags["mcap"]
    mcap = next(bag.glob("*.mcap"))
    cut = tmp_path / "cut"
    cut.mkdir()
    (cut / "metadata.yaml").write_text((bag / "metadata.yaml").read_text())
    (cut / mcap.name.replace(bag.name, "cut")).write_bytes(
        mcap.read_bytes()[: mcap.stat().st_size // 2]
    )
    text = (cut / "metadata.yaml").read_text().replace(bag.name, "cut")
    (cut / "metadata.yaml").write_text(text)
    err = _one_line_error(capsys, ["import", str(cut), "--out", str(out)])
    assert "truncated" in err and not out.exists()
    # an existing output: the import, then the export again
    assert main(["import", str(bag), "--out", str(out)]) == 0
    capsys.readouterr()
    before = sorted(out.rglob("*"))
    err = _one_line_error(capsys, ["import", str(bag), "--out", str(out)])
    assert "exists already" in err and sorted(out.rglob("*")) == before
    err = _one_line_error(capsys, ["export", str(run_dir), "--to", "bag", "--out", str(bag.parent)])
    assert "exists already" in err
    err = _one_line_error(capsys, ["export", str(tmp_path), "--to", "bag", "--out", str(out)])
    assert "meta.json" in err
    # a run that fails while it is written: the bag's folder is not left behind
    broken = tmp_path / "broken"
    broken.mkdir()
    meta = json.loads((run_dir / "meta.json").read_text())
    del meta["scene"]
    (broken / "meta.json").write_text(json.dumps(meta))
    (broken / "ticks.jsonl").write_text((run_dir / "ticks.jsonl").read_text())
    fresh = tmp_path / "fresh"
    err = _one_line_error(capsys, ["export", str(broken), "--to", "bag", "--out", str(fresh)])
    assert "scene" in err and not fresh.exists()


def test_a_missing_rosbags_is_one_line(
    monkeypatch: pytest.MonkeyPatch, run_dir: Path, tmp_path: Path
) -> None:
    for name in ("rosbags", "rosbags.rosbag2", "rosbags.typesys"):
        monkeypatch.setitem(sys.modules, name, None)
    with pytest.raises(BagError) as exc:
        export_runs(run_dir, tmp_path)
    assert str(exc.value) == INSTALL_HINT == 'rosbags is not installed: pip install -e ".[ros]"'
    assert not list(tmp_path.iterdir())


def test_rosbags_is_imported_only_in_sandbox_bags_and_only_lazily() -> None:
    names = [
        "sandbox.bags",
        "sandbox.bags.writer",
        "sandbox.bags.importer",
        "sandbox.bags.live",
        "sandbox.bags.export",
        "sandbox.cli.export",
        "sandbox.cli.import_bag",
        "sandbox.cli.robot",
        "agents.stretch.session",
    ]
    code = (
        "import sys\nfor n in sys.argv[1:]: __import__(n)\n"
        "print(sorted(m for m in sys.modules if m.startswith('rosbags')))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code, *names], cwd=ROOT, capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == "[]"
    users = sorted(
        p.relative_to(ROOT).as_posix()
        for folder in ("agents", "sandbox", "scenes")
        for p in (ROOT / folder).rglob("*.py")
        if "rosbags" in imports_of(p)
    )
    assert users and all(u.startswith("sandbox/bags/") for u in users)


def imports_of(path: Path) -> set[str]:
    """Top-level names of every module `path` imports, lazy imports included."""
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.add(node.module.split(".")[0])
    return out


def test_the_pmf_text_reads_back() -> None:
    from sandbox.bags.tracks import parse_pmf
    from sandbox.bags.writer import pmf_text

    text = "Prior:\n  p(LEFT  | state) = 0.900\n  p(RIGHT | state) = 0.100\n" + pmf_text(
        [0.25, 0.75], ("LEFT", "RIGHT")
    )
    assert parse_pmf(text) == [0.25, 0.75]
    assert json.dumps(layout.yaw_quaternion(0.0)) == "[0.0, 0.0, 0.0, 1.0]"
