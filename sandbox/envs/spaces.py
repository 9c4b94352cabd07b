"""The environments' spaces: what an agent observes (the `Observation`, as a Dict or a flat Box)
and what it commands (the robot's (v, omega) or the person's planar velocity).

Observation bounds are an envelope of what the world can produce (the workspace grown by the
team's reach, generous speeds), finite so that learning libraries can normalise them; values
are the measured ones, never clipped. Map frame, SI units, float64 throughout (the actions
reach the world unrounded, so an episode driven through an environment can be bit-identical
with the same trial run by the CLI).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from gymnasium import spaces

from agents.types import OBSERVATION_COLUMNS, HumanCommand, Observation, RobotCommand
from scenes.model import Scene

__all__ = [
    "BOX_COLUMNS",
    "FIELDS",
    "action_space",
    "box_observation",
    "dict_observation",
    "human_command",
    "observation_space",
    "robot_command",
]

# the Dict observation: the Observation's fields, each a 1-d float64 array
FIELDS = (
    ("t", 1),
    ("tf_map_robot", 3),
    ("v_robot", 2),
    ("wrist_yaw", 1),
    ("tf_map_human", 3),
    ("v_map_human", 2),
    ("odom_age", 1),
    ("mocap_age", 1),
)
BOX_COLUMNS = ("t", *OBSERVATION_COLUMNS)  # the flat Box: t, then the recorder's obs columns
SPEED = 5.0  # m/s, bound of every tracked or measured linear speed
TURN = 4.0 * math.pi  # rad/s, bound of the measured yaw rate
AGE = 10.0  # s, bound of the odometry's and motion capture's ages
YAW_ROOM = 0.5  # rad the wrist yaw bound leaves beyond its stops (the joint gives a little)
REACH_ROOM = 1.0  # m beyond the team's reach round the workspace


def _box(low: list[float], high: list[float]) -> spaces.Box:
    lo, hi = np.array(low, dtype=np.float64), np.array(high, dtype=np.float64)
    return spaces.Box(lo, hi, dtype=np.float64)


def observation_space(scene: Scene, max_time: float, form: str) -> spaces.Space[Any]:
    """The observation space: a Dict of `FIELDS` (`form == "dict"`) or a Box of `BOX_COLUMNS`.

    Args:
        scene: sets the position bounds (its workspace grown by the stick's length, the
            wrist's offset and `REACH_ROOM`) and the wrist yaw bounds.
        max_time: s, the bound of `t`.
    """
    ws = scene.workspace
    room = scene.stick_length + math.hypot(*scene.wrist_xy) + REACH_ROOM
    x0, x1, y0, y1 = ws.x_min - room, ws.x_max + room, ws.y_min - room, ws.y_max + room
    lo, hi = scene.wrist_yaw_limits
    pose_lo, pose_hi = [x0, y0, -math.pi], [x1, y1, math.pi]
    bounds = {
        "t": ([0.0], [max_time + 1.0]),
        "tf_map_robot": (pose_lo, pose_hi),
        "v_robot": ([-SPEED, -TURN], [SPEED, TURN]),
        "wrist_yaw": ([lo - YAW_ROOM], [hi + YAW_ROOM]),
        "tf_map_human": (pose_lo, pose_hi),
        "v_map_human": ([-SPEED, -SPEED], [SPEED, SPEED]),
        "odom_age": ([0.0], [AGE]),
        "mocap_age": ([0.0], [AGE]),
    }
    if form == "box":
        low = [x for name, _ in FIELDS for x in bounds[name][0]]
        high = [x for name, _ in FIELDS for x in bounds[name][1]]
        return _box(low, high)
    return spaces.Dict({name: _box(*bounds[name]) for name, _ in FIELDS})


def dict_observation(obs: Observation) -> dict[str, np.ndarray]:
    """The Dict form of `obs` (new arrays each call)."""
    return {
        "t": np.array([obs.t]),
        "tf_map_robot": np.array(obs.tf_map_robot, dtype=np.float64),
        "v_robot": np.array(obs.v_robot, dtype=np.float64),
        "wrist_yaw": np.array([obs.wrist_yaw]),
        "tf_map_human": np.array(obs.tf_map_human, dtype=np.float64),
        "v_map_human": np.array(obs.v_map_human, dtype=np.float64),
        "odom_age": np.array([obs.odom_age]),
        "mocap_age": np.array([obs.mocap_age]),
    }


def box_observation(obs: Observation) -> np.ndarray:
    """The Box form of `obs`, `(14,)` in `BOX_COLUMNS` order."""
    return np.array([obs.t, *obs.as_row()], dtype=np.float64)


def action_space(role: str, v_min: float, v_max: float, omega_max: float) -> spaces.Box:
    """The robot's `(v m/s, omega rad/s)` within the planner's limits, or the person's planar
    velocity in units of `world.person_max_speed` (each component in [-1, 1])."""
    if role == "robot":
        return _box([v_min, -omega_max], [v_max, omega_max])
    return _box([-1.0, -1.0], [1.0, 1.0])


def _pair(action: Any, what: str) -> tuple[float, float]:
    a = np.asarray(action, dtype=np.float64).reshape(-1)
    if a.shape != (2,):
        raise ValueError(f"{what} action: expected 2 numbers, got shape {np.shape(action)}")
    return float(a[0]), float(a[1])


def robot_command(action: Any) -> RobotCommand:
    """The robot's command of an action `(v, omega)`; the safety layer bounds it as any other."""
    v, omega = _pair(action, "robot")
    return RobotCommand(v, omega)


def human_command(action: Any, max_speed: float) -> HumanCommand:
    """The person's command of an action in units of `max_speed` (m/s); the world clips the
    speed to `max_speed`."""
    ax, ay = _pair(action, "person")
    return HumanCommand(ax * max_speed, ay * max_speed)
