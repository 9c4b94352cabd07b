"""Read scene TOML files into validated, frozen `Scene` objects.

Every problem raises `SceneError` naming the file, the key path and what was expected, e.g.
`scenes/lab.toml: obstacles[0].size: expected [width, height], two positive numbers (m), got
[0.15, -1]`. Unknown keys are errors (with a suggestion for a near miss), so a typo never
silently falls back to a default.
"""

from __future__ import annotations

import math
import re
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from scenes.checks import check_scene
from scenes.model import (
    PERSON_RADIUS,
    STRETCH_BASE_SIZE,
    STRETCH_WRIST_YAW_LIMITS,
    Obstacle,
    Scene,
    SceneError,
    Start,
    Wall,
    Workspace,
    did_you_mean,
)
from scenes.robots import MODELS, StretchModel
from scenes.toml_table import MISSING, Problems, Table, is_number, read_toml

__all__ = [
    "SCENE_DIR",
    "SceneError",
    "load_scene",
    "parse_scene",
    "parse_scene_text",
    "scene_names",
]

SCENE_DIR = Path(__file__).resolve().parent
START_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_-]*\Z")  # start names go into paths and the CLI

TOP_KEYS = (
    "description",
    "workspace",
    "goal",
    "stick",
    "robot",
    "person",
    "obstacles",
    "walls",
    "starts",
)
ROBOT_KEYS = ("model", "wrist_xy", "lift_height", "arm_extension", "wrist_yaw_limits", "base_size")
OBSTACLE_KEYS = {
    "box": ("kind", "centre", "size", "angle"),
    "circle": ("kind", "centre", "radius"),
    "polygon": ("kind", "vertices"),
}


def _obstacle(source: str, raw: Any, path: str, found: Problems | None = None) -> Obstacle:
    kinds = ", ".join(f'"{k}"' for k in OBSTACLE_KEYS)
    if not isinstance(raw, dict):
        raise SceneError(source, path, f"an obstacle table with kind = {kinds}", raw)
    kind = raw.get("kind", MISSING)
    if kind is MISSING:
        raise SceneError(source, f"{path}.kind", f"one of {kinds} (the key is missing)")
    if not isinstance(kind, str) or kind not in OBSTACLE_KEYS:
        hint = did_you_mean(kind, OBSTACLE_KEYS) if isinstance(kind, str) else ""
        raise SceneError(source, f"{path}.kind", f"one of {kinds}", kind, hint)
    problems = found.errors if found is not None else None
    t = Table(source, raw, path, OBSTACLE_KEYS[kind], error=SceneError, problems=problems)
    if kind == "box":
        centre = t.vector("centre", "[x, y]", unit="m")
        size = t.vector("size", "[width, height]", unit="m")
        if min(size) <= 0:
            raise t.fail("size", "[width, height], two positive numbers (m)", list(size))
        return Obstacle("box", centre, size=size, angle=t.number("angle", 0.0, unit="rad"))
    if kind == "circle":
        centre = t.vector("centre", "[x, y]", unit="m")
        return Obstacle("circle", centre, radius=t.number("radius", unit="m", low="positive"))
    return _polygon(t)


def _polygon(t: Table) -> Obstacle:
    what = "[[x, y], ...], at least 3 points (m), convex"
    raw = t.get("vertices", MISSING, what)
    if not isinstance(raw, list) or len(raw) < 3:
        raise t.fail("vertices", what, raw)
    for i, p in enumerate(raw):
        if not (isinstance(p, list) and len(p) == 2 and all(is_number(x) for x in p)):
            key = f"{t.key('vertices')}[{i}]"
            raise SceneError(t.source, key, "[x, y], 2 finite numbers (m)", p)
    v = np.array(raw, dtype=float)
    e = np.roll(v, -1, axis=0) - v  # edge i from vertex i to i + 1
    if not np.all(np.sum(e * e, axis=1) > 0):
        raise t.fail("vertices", "distinct consecutive vertices", raw)
    turn = e[:, 0] * np.roll(e, -1, axis=0)[:, 1] - e[:, 1] * np.roll(e, -1, axis=0)[:, 0]
    area2 = float(np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1]))
    size2 = float(np.max(np.sum(e * e, axis=1)))
    if not abs(area2) > 1e-9 * size2:
        raise t.fail("vertices", "a polygon with a non-zero area (m)", raw)
    if np.any(np.sign(area2) * turn < -1e-12 * size2):
        raise t.fail("vertices", "a convex polygon (split a concave obstacle into several)", raw)
    if area2 < 0:  # store counter-clockwise
        v, area2 = v[::-1], -area2
    nxt = np.roll(v, -1, axis=0)
    w = v[:, 0] * nxt[:, 1] - nxt[:, 0] * v[:, 1]
    cx = float(np.sum((v[:, 0] + nxt[:, 0]) * w) / (3.0 * area2))
    cy = float(np.sum((v[:, 1] + nxt[:, 1]) * w) / (3.0 * area2))
    return Obstacle("polygon", (cx, cy), vertices=tuple((float(x), float(y)) for x, y in v))


def _start(starts: Table, name: Any) -> Start:
    if not (isinstance(name, str) and START_NAME.match(name)):
        what = "a start name of letters, digits, '_' or '-' that begins with a letter"
        raise starts.fail(str(name), what, name)
    t = starts.table(name, ("robot", "wrist_yaw", "human_heading", "description"))
    return Start(
        name,
        t.vector("robot", "[x, y, heading]", unit="m, m, rad"),
        t.number("wrist_yaw", unit="rad"),
        t.number("human_heading", unit="rad") if "human_heading" in t.value else None,
        t.text("description", ""),
    )


def parse_scene(data: Any, source: str, name: str) -> Scene:
    """Validate a parsed TOML document (a dict) into a `Scene`.

    Args:
        data: the document, as `tomllib` returns it.
        source: the file name used in error messages (and stored as `Scene.source`).
        name: the scene's name (usually the file's stem).
    Raises:
        SceneError: naming `source`, the key path and what was expected for every problem
            found (one per line of its message, in `problems` one by one); the geometric
            checks of `scenes.checks` run once the values themselves are right.
    """
    found = Problems()
    a = found.attempt
    top = Table(source, data, "", TOP_KEYS, error=SceneError, problems=found.errors)
    workspace = a(lambda: _workspace(top.table("workspace", ("x", "y", "walls"))), None)
    goal = a(lambda: top.table("goal", ("xy", "radius")), None)
    goal_xy = a(lambda: goal.vector("xy", "[x, y]", unit="m"), None) if goal else None
    goal_r = 0.25
    if goal is not None:
        goal_r = a(lambda: goal.number("radius", 0.25, unit="m", low="positive"), 0.25)
    stick = a(lambda: top.table("stick", ("length", "mass"), {}), None)
    length, mass = 0.9144, 0.05
    if stick is not None:
        length = a(lambda: stick.number("length", 0.9144, unit="m", low="positive"), 0.9144)
        mass = a(lambda: stick.number("mass", 0.05, unit="kg", low="positive"), 0.05)
    robot = a(lambda: _robot(top.table("robot", ROBOT_KEYS, {}), found), None)
    person = a(lambda: top.table("person", ("radius",), {}), None)
    radius = PERSON_RADIUS
    if person is not None:
        radius = a(lambda: person.number("radius", PERSON_RADIUS, unit="m", low="positive"), radius)
    obstacles: list[Obstacle] = []
    raw: Any
    for i, raw in enumerate(a(lambda: top.array("obstacles"), [])):
        ob = a(partial(_obstacle, source, raw, f"obstacles[{i}]", found), None)
        obstacles += [ob] if ob is not None else []
    walls: list[Wall] = []
    for i, raw in enumerate(a(lambda: top.array("walls"), [])):
        wall = a(partial(_wall, source, raw, f"walls[{i}]", found), None)
        walls += [wall] if wall is not None else []
    starts: list[Start] = a(lambda: _starts(top), [])
    description = a(lambda: top.text("description", ""), "")
    found.raise_any(SceneError)
    assert workspace is not None and goal_xy is not None and robot is not None
    scene = Scene(
        name=name,
        description=description,
        workspace=workspace,
        obstacles=tuple(obstacles),
        goal=goal_xy,
        goal_radius=goal_r,
        stick_length=length,
        stick_mass=mass,
        **robot,
        person_radius=radius,
        starts=tuple(starts),
        walls=tuple(walls),
        source=source,
    )
    check_scene(scene)
    return scene


def _workspace(ws: Table) -> Workspace:
    x = ws.vector("x", "[min, max]", unit="m")
    y = ws.vector("y", "[min, max]", unit="m")
    for key, (lo, hi) in (("x", x), ("y", y)):
        if not hi > lo:
            raise ws.fail(key, "[min, max] with min < max (m)", [lo, hi])
    return Workspace(x[0], x[1], y[0], y[1], ws.flag("walls", False))


def _starts(top: Table) -> list[Start]:
    """Every `[starts.NAME]` table; all their problems at once."""
    starts = top.table("starts", None)
    if not starts.value:
        raise top.fail("starts", "at least one [starts.NAME] table (e.g. [starts.side])")
    found = Problems()
    out = [found.attempt(partial(_start, starts, n), None) for n in starts.value]
    found.raise_any(SceneError)
    return [s for s in out if s is not None]


def _model(t: Table) -> StretchModel | None:
    """The Stretch model `robot.model` names (None when the key is absent)."""
    if "model" not in t.value:
        return None
    name = t.text("model")
    if name in MODELS:
        return MODELS[name]
    known = ", ".join(f'"{m.name}" ({m.title})' for m in MODELS.values())
    by_params = [m.name for m in MODELS.values() if m.params.lower() == name.lower()]
    hint = did_you_mean(by_params[0] if by_params else name.upper(), MODELS)
    raise t.fail("model", f"one of the Stretch models {known}", name, hint)


def _robot(t: Table, found: Problems | None = None) -> dict[str, Any]:
    """The `[robot]` table as Scene fields: a named model gives the wrist's stops and position
    (scenes.robots) and the lift's and arm's travel; the keys set in the table win. With
    `found`, every key's problem is collected there (and raised together at the end)."""
    own = found is None
    found = found or Problems()
    a = found.attempt
    model = a(lambda: _model(t), None)
    lift = a(lambda: _travel(t, model, "lift_height", 0.9, "positive"), 0.9)
    arm = a(lambda: _travel(t, model, "arm_extension", 0.155, "non-negative"), 0.155)
    xy = model.wrist_xy(arm) if model is not None else (-0.0214, -0.30)
    stops = model.wrist_yaw_limits if model is not None else STRETCH_WRIST_YAW_LIMITS
    lo, hi = a(lambda: _yaw_limits(t, stops), stops)
    base_size = a(lambda: _base_size(t), STRETCH_BASE_SIZE)
    wrist_xy = a(lambda: t.vector("wrist_xy", "[x, y]", xy, unit="m, base frame"), xy)
    if own:
        found.raise_any(SceneError)
    return {
        "robot_model": model.name if model is not None else "",
        "wrist_xy": wrist_xy,
        "lift_height": lift,
        "arm_extension": arm,
        "wrist_yaw_limits": (lo, hi),
        "base_size": base_size,
    }


def _travel(t: Table, model: StretchModel | None, key: str, default: float, low: str) -> float:
    """`robot.lift_height` or `robot.arm_extension`, within the model's travel when named."""
    value = t.number(key, default, unit="m", low=low)
    if model is not None:
        lo, hi = model.lift_range if key == "lift_height" else model.arm_range
        if not lo <= value <= hi:
            travel = f"{lo:g} to {hi:g} m, the {model.name}'s {key.split('_')[0]} travel"
            raise t.fail(key, f"a value within {travel} (robot.model)", value)
    return value


def _yaw_limits(t: Table, stops: tuple[float, float]) -> tuple[float, float]:
    lo, hi = t.vector("wrist_yaw_limits", "[min, max]", stops, unit="rad")
    if not (lo <= 0.0 <= hi and hi - lo <= 4.0 * math.pi):  # > 2 pi: a wrist without stops
        raise t.fail(
            "wrist_yaw_limits",
            "[min, max] rad with min <= 0 <= max and max - min <= 4 pi (0: along the arm)",
            [lo, hi],
        )
    return lo, hi


def _base_size(t: Table) -> tuple[float, float]:
    base_size = t.vector("base_size", "[length, width]", STRETCH_BASE_SIZE, unit="m")
    if not min(base_size) > 0:
        raise t.fail("base_size", "[length, width], two positive lengths (m)", list(base_size))
    return base_size  # type: ignore[no-any-return]


def _wall(source: str, raw: Any, path: str, found: Problems | None = None) -> Wall:
    problems = found.errors if found is not None else None
    t = Table(source, raw, path, ("a", "b", "thickness"), error=SceneError, problems=problems)
    a, b = t.vector("a", "[x, y]", unit="m"), t.vector("b", "[x, y]", unit="m")
    if a == b:
        raise t.fail("b", "an end point different from a (m)", list(b))
    return Wall(a, b, t.number("thickness", 0.05, unit="m", low="positive"))


def _display(path: Path) -> str:
    """`path` relative to the working directory when it lies under it."""
    try:
        return str(path.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def load_scene(name_or_path: str | Path) -> Scene:
    """Load a scene by name (`lab` → `scenes/lab.toml`) or by path.

    Raises:
        SceneError: an unknown name, an unreadable file, invalid TOML or an invalid scene.
    """
    text = str(name_or_path)
    p = Path(name_or_path)
    names = scene_names()
    if not (p.suffix == ".toml" or "/" in text or "\\" in text or p.is_file()):
        if text not in names:
            what = f"a scene name ({', '.join(names)}) or the path of a .toml file"
            raise SceneError(text, "scene", what, None, did_you_mean(text, names))
        p = SCENE_DIR / f"{text}.toml"
    source = _display(p)
    try:
        text = p.read_bytes().decode("utf-8")
    except FileNotFoundError:
        hint = f" (the scene {p.stem!r} is loaded by its name)" if p.stem in names else ""
        raise SceneError(
            source, "file", "an existing scene file (no such file)", None, hint
        ) from None
    except IsADirectoryError:
        raise SceneError(source, "file", "a scene file (this is a directory)") from None
    except OSError as exc:
        raise SceneError(source, "file", f"a readable scene file ({exc.strerror})") from None
    except UnicodeDecodeError as exc:
        raise SceneError(source, "file", f"UTF-8 text (byte {exc.start} is not)") from None
    return parse_scene_text(text, source, p.stem)


def parse_scene_text(text: str, source: str, name: str) -> Scene:
    """Parse and validate the TOML text of a scene; raises `SceneError` (see `parse_scene`)."""
    return parse_scene(read_toml(text, source, SceneError), source, name)


def scene_names() -> list[str]:
    """Names of the scenes shipped in `scenes/`."""
    return sorted(p.stem for p in SCENE_DIR.glob("*.toml"))
