"""The bag layout: topic names and types, frame names, the typestore, stamps and headings.

The study's topics (`STUDY_TOPICS`) and frames (`STUDY_FRAMES`) are what a bag must hold to be
imported; the others (`EXTRA_TOPICS`) are this project's additions under their own names. The
table with what each topic carries is in the package docstring (`sandbox.bags`).
"""

from __future__ import annotations

import math
from datetime import datetime
from functools import lru_cache
from typing import Any

MAP, BASE, HUMAN, OBJECT = "map", "base_link", "human_1", "object_center"
# (parent, child) of the three transforms on /tf
TF_ROBOT, TF_HUMAN, TF_OBJECT = (MAP, BASE), (MAP, HUMAN), (BASE, OBJECT)
STUDY_FRAMES = (TF_ROBOT, TF_HUMAN, TF_OBJECT)

TF = "/tf"
CMD_VEL = "/stretch/cmd_vel"
ODOM = "/odom"
HUMAN_TWIST = "/human_1/twist"
RUNSTOP = "/is_runstopped"
PMF = "/passing_strategy/pmf"
VRNN_PATH = "/vrnn_mppi/vis/path_object_center"

STUDY_TOPICS = {
    TF: "tf2_msgs/msg/TFMessage",
    CMD_VEL: "geometry_msgs/msg/TwistStamped",
    ODOM: "nav_msgs/msg/Odometry",
    HUMAN_TWIST: "geometry_msgs/msg/TwistStamped",
    RUNSTOP: "std_msgs/msg/Bool",
}
ALGORITHM_TOPICS = {PMF: "std_msgs/msg/String", VRNN_PATH: "nav_msgs/msg/Path"}

JOINTS = "/joint_states"
HUMAN_CMD = "/cotransport/human_cmd"
POSTERIOR = "/cotransport/posterior"
ENTROPY = "/cotransport/entropy"
PLAN = "/cotransport/plan"
ROLLOUTS = "/cotransport/rollouts/"  # + index
AGENT = "/cotransport/agent"
EVENTS = "/cotransport/events"
OUTCOME = "/cotransport/outcome"
META = "/cotransport/meta"
SCENE = "/cotransport/scene"
STICK = "/cotransport/stick"
ROLLOUTS_SHOWN = 5  # sampled rollouts written as paths

EXTRA_TOPICS = {
    JOINTS: "sensor_msgs/msg/JointState",
    HUMAN_CMD: "geometry_msgs/msg/TwistStamped",
    POSTERIOR: "std_msgs/msg/Float64MultiArray",
    ENTROPY: "std_msgs/msg/Float64",
    PLAN: "nav_msgs/msg/Path",
    **{f"{ROLLOUTS}{k}": "nav_msgs/msg/Path" for k in range(ROLLOUTS_SHOWN)},
    AGENT: "std_msgs/msg/String",
    EVENTS: "rcl_interfaces/msg/Log",
    OUTCOME: "std_msgs/msg/String",
    META: "std_msgs/msg/String",
    SCENE: "visualization_msgs/msg/MarkerArray",
    STICK: "visualization_msgs/msg/Marker",
}
WRIST_JOINT = "joint_wrist_yaw"  # the Stretch's joint name
MARKER_PERIOD_S = 1.0  # s, scene and stick markers are repeated this often
STORAGES = ("mcap", "sqlite3")


@lru_cache(maxsize=1)
def typestore() -> Any:
    """The ROS 2 Humble typestore of rosbags (see the package docstring for why Humble)."""
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_HUMBLE)


def yaw_quaternion(yaw: float) -> tuple[float, float, float, float]:
    """(x, y, z, w) of a rotation by `yaw` rad about z."""
    return (0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw))


def quaternion_yaw(z: float, w: float) -> float:
    """The yaw (rad, in (-pi, pi]) of a yaw-only quaternion, as the released analysis reads it."""
    yaw = 2.0 * math.atan2(z, w)
    if yaw > math.pi:
        yaw -= 2.0 * math.pi
    elif yaw <= -math.pi:
        yaw += 2.0 * math.pi
    return yaw


def origin_ns(meta: dict[str, Any]) -> int:
    """The bag clock's origin (ns since the epoch): the run's `created` time, whole ms; else 0."""
    created = meta.get("created")
    if isinstance(created, str):
        try:
            return int(round(datetime.fromisoformat(created).timestamp() * 1e3)) * 1_000_000
        except ValueError:
            return 0
    return 0


def to_ns(t: float) -> int:
    """Seconds → integer nanoseconds (the tick times of a recording are exact to 1 ns)."""
    return int(round(t * 1e9))
