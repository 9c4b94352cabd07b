"""Scene files: the shipped scenes load, and every kind of mistake is a SceneError that names
the file, the key path and what was expected."""

from __future__ import annotations

import copy
import math
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from agents.geometry import stick_ends as agent_stick_ends
from agents.geometry import stick_pose
from scenes.checks import stick_ends
from scenes.loader import SCENE_DIR, SceneError, load_scene, parse_scene, scene_names
from scenes.model import UnknownStartError

SRC = "test.toml"


def lab_doc() -> dict[str, Any]:
    """A fresh copy of the lab's TOML document."""
    return tomllib.loads((SCENE_DIR / "lab.toml").read_text(encoding="utf-8"))


def error_of(doc: Any) -> str:
    with pytest.raises(SceneError) as info:
        parse_scene(doc, SRC, "test")
    message = str(info.value)
    assert message.startswith(f"{SRC}: {info.value.key}: expected "), message
    return message


def edited(path: str, value: Any = ..., *, delete: bool = False) -> dict[str, Any]:
    """The lab document with the value at `path` (`a.b`, `obstacles.0.size`) set or deleted."""
    doc = lab_doc()
    *parents, last = path.split(".")
    node: Any = doc
    for p in parents:
        node = node[int(p)] if isinstance(node, list) else node[p]
    key: Any = int(last) if isinstance(node, list) else last
    if delete:
        del node[key]
    else:
        node[key] = value
    return doc


def test_shipped_scenes_load() -> None:
    names = scene_names()
    assert {"lab", "two_obstacles", "corridor"} <= set(names)
    for name in names:
        scene = load_scene(name)
        assert scene.name == name and scene.description and scene.starts


def test_lab_matches_the_study() -> None:
    lab = load_scene("lab")
    ws = lab.workspace
    assert (ws.x_min, ws.x_max, ws.y_min, ws.y_max, ws.walls) == (-0.86, 1.92, -2.85, 2.71, False)
    assert lab.goal == (0.5, -2.5) and lab.goal_radius == 0.40  # the goal region
    assert lab.stick_length == 0.9144 and lab.stick_mass == 0.05
    np.testing.assert_allclose(lab.obstacle_centres(), [[0.5, 0.0]])
    assert lab.start_names == ("side", "behind", "front")


@pytest.mark.parametrize("name", ["lab", "two_obstacles", "corridor"])
def test_starts_put_the_stick_centre_on_the_axis(name: str) -> None:
    scene = load_scene(name)
    for start in scene.starts:
        x, y, _ = stick_pose(
            start.tf_map_robot, scene.wrist_xy, start.wrist_yaw, scene.stick_length
        )
        assert (x, y) == pytest.approx((0.5, 1.6), abs=1e-3), start.name


def test_loader_stick_geometry_matches_agents_geometry() -> None:
    scene = load_scene("lab")
    for start in scene.starts:
        pose = stick_pose(start.tf_map_robot, scene.wrist_xy, start.wrist_yaw, scene.stick_length)
        expected = agent_stick_ends(pose, scene.stick_length)
        for mine, theirs in zip(stick_ends(scene, start), expected, strict=True):
            np.testing.assert_allclose(mine, theirs, atol=1e-12)


def test_start_by_name_and_typo() -> None:
    lab = load_scene("lab")
    assert lab.start("behind").name == "behind"
    with pytest.raises(UnknownStartError) as info:
        lab.start("sdie")
    assert isinstance(info.value, KeyError) and isinstance(info.value, SceneError)
    assert str(info.value) == (
        f"{lab.source}: starts: expected one of the starts side, behind, front, "
        "got 'sdie' (did you mean 'side'?)"
    )
    assert lab.source.endswith("lab.toml")


def test_polygon_is_stored_ccw_with_its_centroid() -> None:
    doc = lab_doc()
    doc["obstacles"] = [{"kind": "polygon", "vertices": [[0, 0], [0, 0.3], [0.6, 0.3], [0.6, 0]]}]
    ob = parse_scene(doc, SRC, "t").obstacles[0]
    assert ob.centre == pytest.approx((0.3, 0.15))
    v = np.array(ob.outline())
    assert np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1]) > 0
    assert float(ob.distance(np.array([0.3, 0.15]))) == 0.0
    assert float(ob.distance(np.array([0.3, 0.5]))) == pytest.approx(0.2)


def test_obstacle_and_wall_distance() -> None:
    doc = lab_doc()
    doc["obstacles"].append({"kind": "circle", "centre": [1.5, -1.0], "radius": 0.1})
    doc["walls"] = [{"a": [-0.8, -1.0], "b": [-0.3, -1.0], "thickness": 0.1}]
    scene = parse_scene(doc, SRC, "t")
    box, circle = scene.obstacles
    pts = np.array([[0.5, 0.0], [0.5, 0.575], [1.5, -1.5]])
    np.testing.assert_allclose(box.distance(pts), [0.0, 0.5, math.hypot(0.925, 1.425)])
    np.testing.assert_allclose(circle.distance(pts[2]), 0.4)
    np.testing.assert_allclose(
        scene.walls[0].distance(np.array([[-0.5, -0.5], [0.0, -1.0]])), [0.45, 0.25]
    )


# (edit, the key path the message must name, a phrase of what was expected)
MISTAKES = [
    (edited("stick.lenght", 1.0), "stick.lenght", "(did you mean 'length'?)"),
    (edited("obstacle", []), "obstacle", "(did you mean 'obstacles'?)"),
    (edited("goal", delete=True), "goal", "the key is missing"),
    (edited("goal.xy", delete=True), "goal.xy", "the key is missing"),
    (edited("starts.side.wrist_yaw", delete=True), "starts.side.wrist_yaw", "missing"),
    (edited("goal.xy", "0.5, -2.5"), "goal.xy", "[x, y], 2 finite numbers (m)"),
    (edited("goal.xy", [0.5]), "goal.xy", "[x, y]"),
    (edited("goal.radius", True), "goal.radius", "positive finite number"),
    (edited("workspace.walls", "no"), "workspace.walls", "true or false"),
    (edited("description", 3), "description", "a string"),
    (edited("stick", 0.9), "stick", "a table with the keys length, mass"),
    (edited("obstacles", {"kind": "box"}), "obstacles", "an array of tables"),
    (edited("obstacles.0.size", [0.15, -1.0]), "obstacles[0].size", "two positive numbers"),
    (edited("goal.radius", -0.25), "goal.radius", "positive"),
    (edited("stick.mass", 0), "stick.mass", "positive"),
    (edited("robot.arm_extension", -0.1), "robot.arm_extension", "non-negative"),
    (edited("robot.wrist_yaw_limits", [0.3, 4.0]), "robot.wrist_yaw_limits", "min <= 0 <= max"),
    (edited("robot.wrist_yaw_limits", [-7.0, 7.0]), "robot.wrist_yaw_limits", "max - min <= 4 pi"),
    (edited("robot.wrist_yaw_limits", [-1.0]), "robot.wrist_yaw_limits", "[min, max]"),
    (edited("workspace.x", [1.92, -0.86]), "workspace.x", "min < max"),
    (edited("workspace.x", [-(10**400), 1.0]), "workspace.x", "finite numbers"),
    (edited("", 1), '""', "one of the known keys description, workspace"),
    (edited("goal.xy", [0.5, -3.5]), "goal.xy", "a goal inside the workspace"),
    (edited("goal.xy", [math.nan, 0.0]), "goal.xy", "finite"),
    (edited("stick.length", math.inf), "stick.length", "finite"),
    (edited("starts.side.wrist_yaw", math.nan), "starts.side.wrist_yaw", "finite"),
    (edited("starts.side.robot", [0.5, 0.0, 0.0]), "starts.side.robot", "clears obstacles[0]"),
    (edited("starts.side.robot", [1.3572, 0.0, -math.pi / 2]), "starts.side", "stick clears"),
    (edited("stick.length", 3.0), "starts.side", "stick lies inside the workspace"),
    (edited("starts.side.robot", [2.5, 1.6, 0.0]), "starts.side.robot", "robot base lies inside"),
    (
        edited("starts.side.wrist_yaw", 4.6),
        "starts.side.wrist_yaw",
        "within robot.wrist_yaw_limits",
    ),
    (edited("starts.Side side", {}), 'starts."Side side"', "a start name of letters"),
    (edited("starts", {}), "starts", "at least one [starts.NAME] table"),
    (edited("obstacles.0.kind", "cube"), "obstacles[0].kind", '"box", "circle", "polygon"'),
    (edited("obstacles.0.kind", delete=True), "obstacles[0].kind", "the key is missing"),
    (edited("obstacles.0.radius", 0.2), "obstacles[0].radius", "one of the known keys kind, "),
    (edited("obstacles.0.centre", [0.5, -2.4]), "obstacles[0]", "clear of the goal disc"),
    (edited("obstacles.0.centre", [5.0, 0.0]), "obstacles[0]", "an obstacle inside the workspace"),
    (
        edited("obstacles.0", {"kind": "polygon", "vertices": [[0, 0], [1, 0], [2, 0]]}),
        "obstacles[0].vertices",
        "a polygon with a non-zero area",
    ),
    (
        edited(
            "obstacles.0", {"kind": "polygon", "vertices": [[0, 0], [1, 0], [0.2, 0.2], [0, 1]]}
        ),
        "obstacles[0].vertices",
        "a convex polygon",
    ),
    (
        edited("obstacles.0", {"kind": "polygon", "vertices": [[0, 0], [1, 0], [0, "1"]]}),
        "obstacles[0].vertices[2]",
        "[x, y]",
    ),
    (
        edited("obstacles.0", {"kind": "polygon", "vertices": [[0, 0], [1, 0], [1, 0], [0, 1]]}),
        "obstacles[0].vertices",
        "distinct consecutive vertices",
    ),
    (edited("walls", [{"a": [0, 0], "b": [0, 0]}]), "walls[0].b", "different from a"),
    (
        edited("walls", [{"a": [0.0, 1.0], "b": [1.0, 1.0]}]),
        "starts.behind.robot",
        "clears walls[0]",
    ),
    ("not a table", "(document)", "a table with the keys description"),
]


@pytest.mark.parametrize(("doc", "key", "phrase"), MISTAKES, ids=[m[1] for m in MISTAKES])
def test_mistakes_name_the_file_key_and_expectation(doc: Any, key: str, phrase: str) -> None:
    message = error_of(doc)
    assert message.startswith(f"{SRC}: {key}: expected "), message
    assert phrase in message, message


def test_person_overlapping_an_obstacle() -> None:
    doc = edited("obstacles.0.centre", [0.043, 1.35])  # 0.175 m from the side start's person
    assert error_of(doc).startswith(
        "test.toml: starts.side: expected a start where the person "
        "clears obstacles[0]; its centre (0.043, 1.600) is 0.18 m from it and it needs 0.20 m"
    )


def test_walls_need_the_bodies_inside_not_only_their_centres() -> None:
    doc = edited("workspace.x", [-0.1, 1.92])  # the side start's person is at x = 0.043
    parse_scene(copy.deepcopy(doc), SRC, "open floor: a marking")
    doc["workspace"]["walls"] = True
    assert "starts.side: expected a start whose person lies inside the workspace" in error_of(doc)


def test_stick_starting_in_the_goal() -> None:
    doc = edited("goal.xy", [0.5, 1.1])
    doc["obstacles"] = []
    assert "stick is outside the goal disc" in error_of(doc)


def write(tmp_path: Path, text: str, name: str = "broken.toml") -> str:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)


def test_file_errors(tmp_path: Path) -> None:
    with pytest.raises(
        SceneError,
        match=r"^labb: scene: expected a scene name \(.*lab.*\) or the "
        r"path of a \.toml file \(did you mean 'lab'\?\)$",
    ):
        load_scene("labb")
    missing = str(tmp_path / "nope.toml")
    with pytest.raises(SceneError, match=f"^{missing}: file: expected an existing scene file"):
        load_scene(missing)
    bad = write(tmp_path, "[goal]\nxy = [0.5,\n")
    with pytest.raises(SceneError, match=rf"^{bad}: end of document: expected valid TOML"):
        load_scene(bad)
    bad = write(tmp_path, "description = 'x'\nworkspace = [1,\nstick = 2\n")
    with pytest.raises(SceneError, match=rf"^{bad}: line 3, column \d+: expected valid TOML"):
        load_scene(bad)
    (tmp_path / "bin.toml").write_bytes(b"\xff\xfe\x00")
    with pytest.raises(SceneError, match=r"bin.toml: file: expected UTF-8 text"):
        load_scene(tmp_path / "bin.toml")


def test_duplicate_start_name_names_the_key(tmp_path: Path) -> None:
    text = (SCENE_DIR / "lab.toml").read_text(encoding="utf-8")
    text += "\n[starts.side]\nrobot = [1.3572, 1.6, 0.0]\nwrist_yaw = 0.0\n"
    path = write(tmp_path, text)
    with pytest.raises(
        SceneError,
        match=rf"^{path}: starts\.side: expected each table declared "
        r"once \(declared again at line \d+, column \d+\)$",
    ):
        load_scene(path)


def test_a_scene_file_by_path_keeps_its_stem(tmp_path: Path) -> None:
    path = write(tmp_path, (SCENE_DIR / "lab.toml").read_text(encoding="utf-8"), "mine.toml")
    scene = load_scene(path)
    assert scene.name == "mine" and scene.source == path
    with pytest.raises(SceneError, match="mine.toml: starts: expected one of the starts"):
        scene.start("nope")


THREE_MISTAKES = """
colour = "red"
[workspace]
x = [-1.5, 1.5]
y = [-3, 3]
[goal]
xy = [0, -2.5]
radius = -1
[stick]
lenght = 0.9
[robot]
lift_height = "high"
[[obstacles]]
kind = "box"
centre = [0.5, 0]
size = [0.3, -0.3]
[starts.side]
robot = [0, 2, 0]
wrist_yaw = "x"
[starts.front]
robot = [0, 2, "north"]
wrist_yaw = 0
"""


def test_every_mistake_of_a_scene_file_is_named_at_once(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    from sandbox.cli import main
    from scenes.loader import SceneError, load_scene

    path = tmp_path / "mine.toml"
    path.write_text(THREE_MISTAKES, encoding="utf-8")
    with pytest.raises(SceneError) as caught:
        load_scene(path)
    keys = [e.key for e in caught.value.problems]
    expected = ["colour", "goal.radius", "stick.lenght", "robot.lift_height"]
    expected += ["obstacles[0].size", "starts.side.wrist_yaw", "starts.front.robot"]
    assert keys == expected
    assert str(caught.value).splitlines() == [str(e) for e in caught.value.problems]
    assert main(["scenes", str(path)]) == 2
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == len(expected) and all(line.startswith("error: ") for line in lines)
    assert "(did you mean 'length'?)" in lines[2]
