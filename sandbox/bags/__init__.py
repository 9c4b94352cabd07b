"""Run directories as ROS 2 bags and back, in the layout of the study's own recordings.

`export_run` writes a run directory (meta.json + ticks.jsonl) as a bag (MCAP or sqlite3),
`import_bag` turns a bag in that layout into run directories, and `BagRecorder` writes the same
bag live while a trial runs. Reading and writing go through `rosbags` (the `[ros]` extra), which
only the modules of this package import, and only inside functions: importing the package needs
no rosbags, and a command that needs it says how to install it.

The topics, one message per tick unless said otherwise (t: the tick's time). The study's:

  /tf                     tf2_msgs/msg/TFMessage: map → base_link (the base, motion capture),
                          map → human_1 (the person), base_link → object_center (the stick's
                          centre), stamped t
  /stretch/cmd_vel        geometry_msgs/msg/TwistStamped: the robot's command (linear.x m/s,
                          angular.z rad/s), frame base_link
  /odom                   nav_msgs/msg/Odometry: the base's measured velocity in twist.twist,
                          stamped at the odometry sample (t − odom_age); pose: the base in map
  /human_1/twist          geometry_msgs/msg/TwistStamped: the person's velocity (map), stamped
                          at the motion-capture sample (t − mocap_age)
  /is_runstopped          std_msgs/msg/Bool: the runstop (the driver's `runstop` truth; False
                          in simulation)
  /passing_strategy/pmf   std_msgs/msg/String: IC-MPC runs only, per plan, the posterior as
                          the released IC-MPC node prints it

This project's, under their own names:

  /joint_states           sensor_msgs/msg/JointState: joint_wrist_yaw position, rad
  /cotransport/human_cmd  geometry_msgs/msg/TwistStamped: the person's command (map), what
                          the `replay:` person replays
  /cotransport/posterior  std_msgs/msg/Float64MultiArray: per plan, P of each strategy (LEFT,
                          RIGHT, ...)
  /cotransport/entropy    std_msgs/msg/Float64: per plan, the posterior's entropy, bits
  /cotransport/plan       nav_msgs/msg/Path: per plan, when recorded, the chosen plan (map)
  /cotransport/rollouts/K nav_msgs/msg/Path: per plan, in --debug recordings, sampled rollout
                          K (K < 5)
  /cotransport/agent      std_msgs/msg/String: per plan, the decision info the recording kept,
                          as JSON
  /cotransport/events     rcl_interfaces/msg/Log: every event, `name` its kind, `msg` its
                          cause, `line` its number, stamped at the event
  /cotransport/outcome    std_msgs/msg/String: once, at the end, {"kind", "cause", "t"}
  /cotransport/meta       std_msgs/msg/String: once, first, the run's meta.json
  /cotransport/scene      visualization_msgs/msg/MarkerArray: every second, the workspace,
                          obstacles, walls and goal (map), the base footprint (base_link) and
                          the person (human_1)
  /cotransport/stick      visualization_msgs/msg/Marker: every second, the stick
                          (object_center)

Headings are yaw-only quaternions (x = y = 0, z = sin(yaw/2), w = cos(yaw/2)). Stamps are
`header.stamp`; the bag's clock starts at the run's `created` time. The message definitions
are ROS 2 Humble's (`layout.typestore()`): Hello Robot's ROS 2 stack for the Stretch and the
study's own deployment run Humble (Ubuntu 22.04), and every type above is the same there as
in later distributions. The metadata is rosbag2 version 8, whose QoS layout Humble reads.
"""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from agents.recording import RecordingError

__all__ = ["BagError", "require_rosbags", "staged"]

INSTALL_HINT = 'rosbags is not installed: pip install -e ".[ros]"'


class BagError(RecordingError):
    """A bag that cannot be read or written; one line naming the bag and what was expected."""


def require_rosbags() -> None:
    """Raise BagError with the install hint when rosbags cannot be imported."""
    try:
        import rosbags.rosbag2  # noqa: F401
        import rosbags.typesys  # noqa: F401
    except ImportError:
        raise BagError(INSTALL_HINT) from None


@contextmanager
def staged(dest: Path, prefix: str) -> Iterator[Path]:
    """A temporary folder inside `dest` (created if needed) to write into and rename from.

    The temporary folder is removed on the way out, and `dest` too when it was made here and
    is still empty, so that a failure leaves nothing behind.
    """
    made = not dest.exists()
    dest.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=prefix, dir=dest))
    try:
        yield tmp
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
        if made and not any(dest.iterdir()):
            dest.rmdir()
