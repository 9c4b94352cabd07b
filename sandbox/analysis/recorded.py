"""What a recording says about the scene and the bodies: the scene back from meta.json, the
stick, robot and person trajectories, the forces and the agent's belief.

A recording stores the scene as `dataclasses.asdict(scene)` in `meta["scene"]`; `scene_of`
rebuilds the frozen `Scene` from it, so a recording is analysed (and re-simulated) with exactly
the scene it ran in, even if the scene file changed since.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from agents.geometry import stick_pose
from agents.recording import Recording, RecordingError
from scenes.model import STRETCH_WRIST_YAW_LIMITS, Obstacle, Scene, Start, Wall, Workspace

HUMAN_RADIUS = 0.2  # m, the person's body when the world config does not say
ROBOT_SIZE = (0.34, 0.33)  # m, Stretch base footprint (along the heading, across it)


def _vec(v: Any) -> tuple[float, float]:
    return (float(v[0]), float(v[1]))


def scene_of(meta: dict[str, Any], source: str = "meta.json") -> Scene:
    """The `Scene` a recording ran in, from `meta["scene"]` (the asdict of the Scene)."""
    d = meta.get("scene")
    if not isinstance(d, dict):
        raise RecordingError(f"{source}: scene: expected the recorded scene as a table")
    try:
        obstacles = tuple(
            Obstacle(
                kind=o["kind"],
                centre=_vec(o["centre"]),
                size=_vec(o.get("size", (0.0, 0.0))),
                angle=float(o.get("angle", 0.0)),
                radius=float(o.get("radius", 0.0)),
                vertices=tuple(_vec(v) for v in o.get("vertices", ())),
            )
            for o in d["obstacles"]
        )
        starts = tuple(
            Start(
                name=s["name"],
                tf_map_robot=tuple(float(x) for x in s["tf_map_robot"]),  # type: ignore[arg-type]
                wrist_yaw=float(s["wrist_yaw"]),
                human_heading=None if s.get("human_heading") is None else float(s["human_heading"]),
                description=s.get("description", ""),
            )
            for s in d["starts"]
        )
        walls = tuple(
            Wall(_vec(w["a"]), _vec(w["b"]), float(w.get("thickness", 0.05)))
            for w in d.get("walls", ())
        )
        return Scene(
            name=d["name"],
            description=d.get("description", ""),
            workspace=Workspace(**d["workspace"]),
            obstacles=obstacles,
            goal=_vec(d["goal"]),
            goal_radius=float(d["goal_radius"]),
            stick_length=float(d["stick_length"]),
            stick_mass=float(d["stick_mass"]),
            wrist_xy=_vec(d["wrist_xy"]),
            lift_height=float(d["lift_height"]),
            arm_extension=float(d["arm_extension"]),
            wrist_yaw_limits=_vec(d.get("wrist_yaw_limits", STRETCH_WRIST_YAW_LIMITS)),
            starts=starts,
            walls=walls,
            source=d.get("source", ""),
        )
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise RecordingError(f"{source}: scene: expected a recorded scene ({exc!r})") from None


def _truth_xy(rec: Recording, *names: str) -> np.ndarray | None:
    """A truth entry `(n, >=2)` as positions `(n, 2)`, the first of `names` present."""
    for name in names:
        v = rec.truth.get(name)
        if v is not None and v.ndim == 2 and v.shape[1] >= 2 and np.isfinite(v[:, :2]).any():
            return v[:, :2]
    return None


def stick_poses(rec: Recording, scene: Scene) -> np.ndarray:
    """Stick-centre poses `(n, 3)` (m, m, rad): ground truth when recorded, else derived
    from the observed base pose and wrist yaw exactly as the robot does (`stick_pose`)."""
    for name in ("tf_map_obj", "stick", "stick_pose", "obj"):
        v = rec.truth.get(name)
        if v is not None and v.ndim == 2 and v.shape[1] >= 3 and np.isfinite(v).all():
            return v[:, :3]
    robot = np.stack([rec.column("robot_x"), rec.column("robot_y"), rec.column("robot_th")], 1)
    return stick_pose(
        robot, np.asarray(scene.wrist_xy), rec.column("wrist_yaw"), scene.stick_length
    )


def robot_poses(rec: Recording) -> np.ndarray:
    """Robot base poses `(n, 3)` from the observation (motion capture)."""
    return np.stack([rec.column("robot_x"), rec.column("robot_y"), rec.column("robot_th")], 1)


def human_xy(rec: Recording) -> np.ndarray:
    """The person's tracked positions `(n, 2)` (the helmet, in a real pilot)."""
    return np.stack([rec.column("human_x"), rec.column("human_y")], 1)


def world_value(rec: Recording, key: str, default: Any) -> Any:
    """A world-config value from meta.json (`meta["world"][key]`), or `default`."""
    world = rec.meta.get("world") or {}
    return world.get(key, default)


def force_norms(rec: Recording) -> dict[str, np.ndarray]:
    """Interaction force magnitudes (N) per tick from ground truth: `wrist` and `hand`.

    The simulator records `grasp_force` = (wrist, hand), the force each grasp joint transmits
    (joint impulse / dt). Empty when the recording has no such entry (a real pilot without a
    force sensor).
    """
    v = rec.truth.get("grasp_force")
    if v is None or v.ndim != 2 or v.shape[1] < 2:
        return {}
    return {"force_wrist": v[:, 0], "force_hand": v[:, 1]}


def agent_series(rec: Recording, key: str) -> tuple[np.ndarray, np.ndarray] | None:
    """`(t (m,), values (m, ...))` of a decision-info entry at the planning ticks, or None."""
    v = rec.agent.get(key)
    if v is None or v.size == 0 or not np.isfinite(v).any():
        return None
    return rec.agent_t, v
