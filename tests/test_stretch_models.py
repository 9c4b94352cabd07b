"""Stretch models in scenes: `[robot] model = "RE2"` or `"SE3"` gives that robot's wrist yaw
stops, wrist position and lift and arm travel (the keys set in the scene win); a bad name is one
line; the table agrees with stretch_body's parameters."""

from __future__ import annotations

import ast
import contextlib
import copy
import dataclasses
import importlib.util
import math
import tomllib
from pathlib import Path
from typing import Any

import pytest

from scenes.loader import SCENE_DIR, SceneError, load_scene, parse_scene
from scenes.model import STRETCH_WRIST_YAW_LIMITS
from scenes.robots import MODELS, model_of_params, model_with_stops, wrist_yaw_stops

SRC = "test.toml"


def lab_doc(**robot: Any) -> dict[str, Any]:
    """The lab's document with its [robot] table replaced by `robot`."""
    doc = tomllib.loads((SCENE_DIR / "lab.toml").read_text(encoding="utf-8"))
    doc["robot"] = copy.deepcopy(robot)
    return doc


def test_a_model_gives_its_stops_and_wrist_position_and_the_scene_keys_win():
    se3 = parse_scene(lab_doc(model="SE3", arm_extension=0.2), SRC, "t")
    assert se3.wrist_yaw_limits == MODELS["SE3"].wrist_yaw_limits
    assert [round(math.degrees(a), 1) for a in se3.wrist_yaw_limits] == [-80.7, 261.3]
    assert se3.wrist_xy == (-0.0214, -0.145 - 0.2)  # the axis moves out with the arm
    re2 = parse_scene(lab_doc(model="RE2"), SRC, "t")
    assert re2.wrist_yaw_limits == STRETCH_WRIST_YAW_LIMITS  # what a scene without a model gets
    assert re2.wrist_xy == pytest.approx((-0.0214, -0.30))
    own = parse_scene(
        lab_doc(model="SE3", wrist_yaw_limits=[-1.0, 4.4], wrist_xy=[0.0, -0.3]), SRC, "t"
    )
    assert (own.wrist_yaw_limits, own.wrist_xy) == ((-1.0, 4.4), (0.0, -0.3))


def test_the_lab_names_the_study_robot_and_is_the_same_scene_without_it():
    lab = load_scene("lab")
    doc = tomllib.loads((SCENE_DIR / "lab.toml").read_text(encoding="utf-8"))
    assert doc["robot"].pop("model") == "RE2" and lab.robot_model == "RE2"
    assert parse_scene(doc, lab.source, "lab") == dataclasses.replace(lab, robot_model="")


@pytest.mark.parametrize(
    ("name", "hint"),
    [("se3", " (did you mean 'SE3'?)"), ("re2v0", " (did you mean 'RE2'?)"), ("Stretch 3", "")],
)
def test_an_unknown_model_is_one_line_with_the_known_ones(name, hint):
    with pytest.raises(SceneError) as err:
        parse_scene(lab_doc(model=name), SRC, "t")
    assert str(err.value) == (
        f'{SRC}: robot.model: expected one of the Stretch models "RE2" (Stretch 2), "SE3" '
        f"(Stretch 3), got {name!r}{hint}"
    )


def test_a_model_bounds_the_lift_and_the_arm():
    with pytest.raises(SceneError) as err:
        parse_scene(lab_doc(model="RE2", arm_extension=0.6), SRC, "t")
    assert str(err.value) == (
        f"{SRC}: robot.arm_extension: expected a value within 0 to 0.52 m, the RE2's arm travel "
        "(robot.model), got 0.6"
    )
    with pytest.raises(SceneError, match="robot.lift_height: expected a value within 0 to 1.1 m"):
        parse_scene(lab_doc(model="SE3", lift_height=1.2), SRC, "t")
    assert parse_scene(lab_doc(arm_extension=0.6), SRC, "t").arm_extension == 0.6  # no model


def test_the_table_is_stretch_bodys_formula_to_a_tenth_of_a_degree():
    for model, zero_t in (("RE2", 7005), ("SE3", 7136)):
        exact = wrist_yaw_stops(zero_t)
        table = MODELS[model].wrist_yaw_limits
        assert all(abs(math.degrees(a - b)) < 0.05 for a, b in zip(exact, table, strict=True))
        assert MODELS[model].wrist_zero_t == zero_t
    lo, hi = wrist_yaw_stops(7005)
    assert math.isclose(math.degrees(hi - lo), 9340 * 360 / 4096 / 2.4)  # 342 deg apart
    assert model_of_params("SE3") is MODELS["SE3"] and model_of_params("RE1V0") is None
    assert model_with_stops(wrist_yaw_stops(7136), 0.035) is MODELS["SE3"]
    assert model_with_stops(wrist_yaw_stops(7005), 0.035) is MODELS["RE2"]
    assert model_with_stops(wrist_yaw_stops(7500), 0.035) is None


def _assignments(path: Path) -> dict[str, Any]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out: dict[str, Any] = {}
    for n in tree.body:
        if isinstance(n, ast.Assign) and isinstance(n.targets[0], ast.Name):
            with contextlib.suppress(ValueError):  # not a literal
                out[n.targets[0].id] = ast.literal_eval(n.value)
    return out


def test_the_table_matches_the_installed_stretch_body_parameters():
    spec = importlib.util.find_spec("stretch_body")
    if spec is None or not spec.submodule_search_locations:
        pytest.skip("stretch_body is not installed (the [robot] extra)")
    pkg = Path(next(iter(spec.submodule_search_locations)))
    for model, file, wrist in (
        ("RE2", "robot_params_RE2V0.py", "RE2V0_wrist_yaw"),
        ("SE3", "robot_params_SE3.py", "SE3_wrist_yaw_DW3"),
    ):
        params = _assignments(pkg / file)
        template = params["configuration_params_template"]
        m = MODELS[model]
        assert template["robot"]["model_name"] == m.params
        joint = params[wrist]
        assert (joint["range_t"], joint["gr"], joint["flip_encoder_polarity"]) == (
            [0, 9340],
            2.4,
            1,
        )
        assert joint["zero_t"] == template["wrist_yaw"]["zero_t"] == m.wrist_zero_t
        assert tuple(template["lift"]["range_m"]) == m.lift_range
        assert tuple(template["arm"]["range_m"]) == m.arm_range
