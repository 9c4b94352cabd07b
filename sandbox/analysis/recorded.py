"""What a recording says about the bodies: the stick, robot and person trajectories, the forces
and the agent's belief. (The scene it ran in is `scenes.recorded.scene_from_record`.)
"""

from __future__ import annotations

import numpy as np

from agents.geometry import stick_pose
from agents.recording import Recording
from scenes.model import Scene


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


def body_xy(rec: Recording) -> np.ndarray:
    """The person's body centre `(n, 2)` (m): the simulator's true pose when recorded (the disc
    the stick pulls on), else the tracked position (`human_xy`)."""
    got = _truth_xy(rec, "human")
    return got if got is not None else human_xy(rec)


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
