"""A scene back from a recording: `meta["scene"]` (the `dataclasses.asdict` of the `Scene` the
trial ran in) rebuilt into the frozen `Scene`, so a recording is analysed, drawn and
re-simulated with exactly the scene it ran in, even if the scene file changed since.

Recordings made before the scene held the body sizes kept them in `meta["world"]`
(`base_size`, `person_radius`); they are read from there, else the defaults.
"""

from __future__ import annotations

from typing import Any

from scenes import model
from scenes.model import Obstacle, Scene, SceneError, Start, Wall

__all__ = ["scene_from_record"]


def _vec(v: Any) -> tuple[float, float]:
    return (float(v[0]), float(v[1]))


def _obstacle(o: dict[str, Any]) -> Obstacle:
    return Obstacle(
        kind=o["kind"],
        centre=_vec(o["centre"]),
        size=_vec(o.get("size", (0.0, 0.0))),
        angle=float(o.get("angle", 0.0)),
        radius=float(o.get("radius", 0.0)),
        vertices=tuple(_vec(v) for v in o.get("vertices", ())),
    )


def _start(s: dict[str, Any]) -> Start:
    heading = s.get("human_heading")
    return Start(
        name=s["name"],
        tf_map_robot=tuple(float(x) for x in s["tf_map_robot"]),  # type: ignore[arg-type]
        wrist_yaw=float(s["wrist_yaw"]),
        human_heading=None if heading is None else float(heading),
        description=s.get("description", ""),
    )


def scene_from_record(meta: dict[str, Any], source: str = "meta.json") -> Scene:
    """The `Scene` a recording ran in, from its meta.json dict.

    Raises:
        SceneError: naming `source` and `scene` when the entry is missing or of another shape.
    """
    d = meta.get("scene") if isinstance(meta, dict) else None
    if not isinstance(d, dict):
        raise SceneError(source, "scene", "the recorded scene as a table", d)
    world_entry = meta.get("world")
    world: dict[str, Any] = world_entry if isinstance(world_entry, dict) else {}
    try:
        return Scene(
            name=d["name"],
            description=d.get("description", ""),
            workspace=model.Workspace(**d["workspace"]),
            obstacles=tuple(_obstacle(o) for o in d["obstacles"]),
            goal=_vec(d["goal"]),
            goal_radius=float(d["goal_radius"]),
            stick_length=float(d["stick_length"]),
            stick_mass=float(d["stick_mass"]),
            wrist_xy=_vec(d["wrist_xy"]),
            lift_height=float(d["lift_height"]),
            arm_extension=float(d["arm_extension"]),
            wrist_yaw_limits=_vec(d.get("wrist_yaw_limits", model.STRETCH_WRIST_YAW_LIMITS)),
            base_size=_vec(d.get("base_size", world.get("base_size", model.STRETCH_BASE_SIZE))),
            person_radius=float(
                d.get("person_radius", world.get("person_radius", model.PERSON_RADIUS))
            ),
            robot_model=str(d.get("robot_model", "")),
            starts=tuple(_start(s) for s in d["starts"]),
            walls=tuple(
                Wall(_vec(w["a"]), _vec(w["b"]), float(w.get("thickness", 0.05)))
                for w in d.get("walls", ())
            ),
            source=d.get("source", ""),
        )
    except (KeyError, TypeError, ValueError, IndexError, AttributeError) as exc:
        raise SceneError(source, "scene", f"a recorded scene ({exc!r})") from None
