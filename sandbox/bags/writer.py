"""`BagWriter`: the ticks of one run, as the objects of ticks.jsonl, written as a ROS 2 bag.

The export (`sandbox.bags.export`) feeds it the rows of a run directory, the live recorder
(`sandbox.bags.live`) the rows of the ticks as they happen. Every message of a tick is logged at
the tick's time; header stamps say when each sample was taken (see the package docstring for
the topics). With `flush_every` set, what was written reaches the operating system at least
that often (s of wall time; a crash of the process keeps it): the MCAP writer closes its chunk
and flushes it, the sqlite3 writer commits. A bag whose writer never closed has no
metadata.yaml (and an MCAP file no footer); `sandbox.bags.reading` reads it all the same.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Any, Literal

import numpy as np

from agents.geometry import stick_pose_scalar, wrap_scalar
from agents.recording import json_default
from agents.runner import FAULT_KINDS
from agents.types import OUTCOMES
from sandbox.bags import BagError, layout, markers, require_rosbags

BAG_VERSION: Literal[8] = 8  # rosbag2 metadata version; 9 changed the QoS layout that Humble reads


def _f(x: Any) -> float:
    return math.nan if x is None else float(x)


def pmf_text(posterior: list[float], labels: tuple[str, ...]) -> str:
    """The posterior as the released IC-MPC node prints it on /passing_strategy/pmf."""
    lines = ["Posterior:"]
    lines += [
        f"  p({lab:<5} | state, actions) = {p:.6f}"
        for lab, p in zip(labels, posterior, strict=True)
    ]
    return "\n".join(lines)


class BagWriter:
    """Writes one run as a bag at `path` (a new folder): `open`, `write_row` per tick, `close`."""

    def __init__(
        self,
        path: str | Path,
        meta: dict[str, Any],
        storage: str = "mcap",
        *,
        flush_every: float | None = None,
    ) -> None:
        require_rosbags()
        if storage not in layout.STORAGES:
            raise BagError(f"--storage {storage}: expected one of {', '.join(layout.STORAGES)}")
        from scenes.recorded import scene_from_record

        self.path, self.meta, self.storage_name = Path(path), meta, storage
        self.scene = scene_from_record(meta, str(self.path))
        self.origin = layout.origin_ns(meta)
        self.flush_every = flush_every
        got = meta.get("robot")
        robot: dict[str, Any] = got if isinstance(got, dict) else {}
        self.icmpc = str(robot.get("name", "")).startswith("icmpc")
        self.labels = _labels(len(self.scene.obstacles))
        self.ts = layout.typestore()
        self._writer: Any = None
        self._conns: dict[str, Any] = {}
        self._next_markers = -math.inf
        self._last_flush = time.monotonic()
        self._events = 0
        self.messages = 0

    # ---- the bag -------------------------------------------------------------------------
    def open(self) -> None:
        """Create the bag folder (it must not exist) and write the run's meta."""
        from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
        from rosbags.rosbag2.errors import WriterError

        plugin = StoragePlugin.MCAP if self.storage_name == "mcap" else StoragePlugin.SQLITE3
        try:
            self._writer = Writer(self.path, version=BAG_VERSION, storage_plugin=plugin)
            if plugin == StoragePlugin.MCAP:  # zstd chunks: every MCAP reader decompresses them
                self._writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
            self._writer.open()
        except WriterError as exc:
            raise BagError(f"{self.path}: {exc}") from None
        self._writer.set_custom_data("cotransport", "run")
        storage = self._writer.storage
        if self.flush_every is not None and hasattr(storage, "conn"):
            # commits reach the operating system without waiting for the disk (as the run
            # directory's flushes do): a crash keeps them, and the control loop never stalls
            storage.conn.execute("PRAGMA synchronous=OFF")

    def _put(self, topic: str, msg: Any, log_ns: int) -> None:
        conn = self._conns.get(topic)
        if conn is None:
            msgtype = layout.STUDY_TOPICS.get(topic) or layout.ALGORITHM_TOPICS.get(topic)
            msgtype = msgtype or layout.EXTRA_TOPICS[topic]
            conn = self._conns[topic] = self._writer.add_connection(
                topic, msgtype, typestore=self.ts
            )
        self._writer.write(conn, log_ns, self.ts.serialize_cdr(msg, conn.msgtype))
        self.messages += 1

    def flush(self) -> None:
        """Push what was written to the file: close the MCAP chunk, or commit sqlite3."""
        storage = getattr(self._writer, "storage", None)
        if storage is None:
            return
        if hasattr(storage, "close_chunk"):  # rosbags' McapWriter
            if storage.chunk.bio.tell():
                storage.close_chunk()
            storage.bio.flush()
        elif hasattr(storage, "conn"):  # rosbags' Sqlite3Writer
            storage.conn.commit()
        self._last_flush = time.monotonic()

    def close(self) -> None:
        """Write the index, the footer and metadata.yaml. Safe to call twice."""
        if self._writer is not None and self._writer.storage is not None:
            self._writer.close()
        self._writer = None

    def abort(self) -> None:
        """Stop writing without closing the bag (what was flushed stays readable)."""
        if self._writer is not None:
            self._writer.abort()
        self._writer = None

    # ---- one tick ------------------------------------------------------------------------
    def write_row(self, row: dict[str, Any]) -> None:
        """Write the messages of one tick row (i, t, obs, u, h, d, truth[, agent, ev, outcome])."""
        t = float(row["t"])
        ns = self.origin + layout.to_ns(t)
        if row["i"] == 0 or self.messages == 0:
            self._put(layout.META, self._string(json.dumps(self.meta, default=json_default)), ns)
        if t >= self._next_markers:
            self._next_markers = t + layout.MARKER_PERIOD_S - 1e-9
            self._put(layout.SCENE, markers.scene_markers(self.ts, self.scene, self.meta, ns), ns)
            self._put(layout.STICK, markers.stick_marker(self.ts, self.scene, ns), ns)
        self._state(row, ns)
        if row.get("d") and "agent" in row:
            self._decision(row["agent"], ns)
        for ev in row.get("ev") or ():
            self._event(ev, ns)
        if row.get("outcome"):
            kind, cause, t_out = row["outcome"]
            text = json.dumps({"kind": kind, "cause": cause, "t": t_out})
            self._put(layout.OUTCOME, self._string(text), ns)
        if self.flush_every is not None and time.monotonic() - self._last_flush >= self.flush_every:
            self.flush()

    def _state(self, row: dict[str, Any], ns: int) -> None:
        """The study's topics and the per-tick extras."""
        o = [_f(x) for x in row["obs"]]
        rx, ry, rth, v, w, yaw, hx, hy, hth, hvx, hvy, odom_age, mocap_age = o[:13]
        stick = (row.get("truth") or {}).get("stick")
        if not (isinstance(stick, list) and len(stick) >= 3 and None not in stick[:3]):
            sc = self.scene
            stick = stick_pose_scalar((rx, ry, rth), sc.wrist_xy, yaw, sc.stick_length)
        # the stick in the base frame: inverse(map → base_link) ∘ (map → object_center)
        c, s = math.cos(rth), math.sin(rth)
        dx, dy = float(stick[0]) - rx, float(stick[1]) - ry
        obj = (c * dx + s * dy, -s * dx + c * dy, wrap_scalar(float(stick[2]) - rth))
        self._put(
            layout.TF,
            self._tf(
                ns,
                [
                    (layout.TF_ROBOT, (rx, ry, rth)),
                    (layout.TF_HUMAN, (hx, hy, hth)),
                    (layout.TF_OBJECT, obj),
                ],
            ),
            ns,
        )
        u, h = row["u"], row["h"]
        self._put(layout.CMD_VEL, self._twist(ns, layout.BASE, _f(u[0]), 0.0, _f(u[1])), ns)
        self._put(layout.ODOM, self._odom(ns - layout.to_ns(odom_age), (rx, ry, rth), v, w), ns)
        stamp = ns - layout.to_ns(mocap_age)
        self._put(layout.HUMAN_TWIST, self._twist(stamp, layout.MAP, hvx, hvy, 0.0), ns)
        runstop = bool((row.get("truth") or {}).get("runstop") or 0)
        self._put(layout.RUNSTOP, self.ts.types["std_msgs/msg/Bool"](data=runstop), ns)
        self._put(layout.JOINTS, self._joints(ns, yaw), ns)
        self._put(layout.HUMAN_CMD, self._twist(ns, layout.MAP, _f(h[0]), _f(h[1]), 0.0), ns)

    def _decision(self, agent: dict[str, Any], ns: int) -> None:
        """The planning tick's belief, plan, rollouts and info."""
        T = self.ts.types
        post = agent.get("posterior")
        if isinstance(post, list) and post and all(isinstance(p, int | float) for p in post):
            if self.icmpc:
                self._put(layout.PMF, self._string(pmf_text(post, self.labels)), ns)
            layout_msg = T["std_msgs/msg/MultiArrayLayout"](dim=[], data_offset=0)
            data = np.asarray(post, dtype=np.float64)
            msg = T["std_msgs/msg/Float64MultiArray"](layout=layout_msg, data=data)
            self._put(layout.POSTERIOR, msg, ns)
        h = agent.get("entropy_bits")
        if isinstance(h, int | float):
            self._put(layout.ENTROPY, T["std_msgs/msg/Float64"](data=float(h)), ns)
        plan = _xy(agent.get("plan_xy"), 2)
        if plan is not None:
            self._put(layout.PLAN, self._path(ns, plan), ns)
        rollouts = _xy(agent.get("rollouts_xy"), 3)
        if rollouts is not None:
            for k, r in enumerate(rollouts[: layout.ROLLOUTS_SHOWN]):
                self._put(f"{layout.ROLLOUTS}{k}", self._path(ns, r), ns)
        self._put(layout.AGENT, self._string(json.dumps(agent, default=json_default)), ns)

    def _event(self, ev: list[Any], ns: int) -> None:
        t_ev, kind, cause = float(ev[0]), str(ev[1]), str(ev[2])
        level = 40 if kind in OUTCOMES and kind != "goal" else 30 if kind in FAULT_KINDS else 20
        msg = self.ts.types["rcl_interfaces/msg/Log"](
            stamp=self._time(self.origin + layout.to_ns(t_ev)),
            level=level,
            name=kind,
            msg=cause,
            file="",
            function="",
            line=self._events,
        )
        self._events += 1  # `line` numbers the events: their order within one tick survives
        self._put(layout.EVENTS, msg, ns)

    # ---- message builders ----------------------------------------------------------------
    def _time(self, ns: int) -> Any:
        return self.ts.types["builtin_interfaces/msg/Time"](
            sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000
        )

    def _header(self, ns: int, frame: str) -> Any:
        return self.ts.types["std_msgs/msg/Header"](stamp=self._time(ns), frame_id=frame)

    def _string(self, text: str) -> Any:
        return self.ts.types["std_msgs/msg/String"](data=text)

    def _vec(self, x: float, y: float, z: float) -> Any:
        return self.ts.types["geometry_msgs/msg/Vector3"](x=x, y=y, z=z)

    def _quat(self, yaw: float) -> Any:
        qx, qy, qz, qw = layout.yaw_quaternion(yaw)
        return self.ts.types["geometry_msgs/msg/Quaternion"](x=qx, y=qy, z=qz, w=qw)

    def _pose(self, x: float, y: float, yaw: float) -> Any:
        T = self.ts.types
        point = T["geometry_msgs/msg/Point"](x=x, y=y, z=0.0)
        return T["geometry_msgs/msg/Pose"](position=point, orientation=self._quat(yaw))

    def _tf(self, ns: int, frames: list[tuple[tuple[str, str], tuple[float, ...]]]) -> Any:
        T = self.ts.types
        out = []
        for (parent, child), (x, y, yaw) in frames:
            tf = T["geometry_msgs/msg/Transform"](
                translation=self._vec(x, y, 0.0), rotation=self._quat(yaw)
            )
            out.append(
                T["geometry_msgs/msg/TransformStamped"](
                    header=self._header(ns, parent), child_frame_id=child, transform=tf
                )
            )
        return T["tf2_msgs/msg/TFMessage"](transforms=out)

    def _twist(self, ns: int, frame: str, vx: float, vy: float, wz: float) -> Any:
        T = self.ts.types
        twist = T["geometry_msgs/msg/Twist"](
            linear=self._vec(vx, vy, 0.0), angular=self._vec(0.0, 0.0, wz)
        )
        return T["geometry_msgs/msg/TwistStamped"](header=self._header(ns, frame), twist=twist)

    def _odom(self, ns: int, pose: tuple[float, float, float], v: float, w: float) -> Any:
        T = self.ts.types
        cov = np.zeros(36, dtype=np.float64)
        twist = T["geometry_msgs/msg/Twist"](
            linear=self._vec(v, 0.0, 0.0), angular=self._vec(0.0, 0.0, w)
        )
        return T["nav_msgs/msg/Odometry"](
            header=self._header(ns, layout.MAP),
            child_frame_id=layout.BASE,
            pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=self._pose(*pose), covariance=cov),
            twist=T["geometry_msgs/msg/TwistWithCovariance"](twist=twist, covariance=cov),
        )

    def _joints(self, ns: int, yaw: float) -> Any:
        return self.ts.types["sensor_msgs/msg/JointState"](
            header=self._header(ns, layout.BASE),
            name=[layout.WRIST_JOINT],
            position=np.array([yaw], dtype=np.float64),
            velocity=np.zeros(0),
            effort=np.zeros(0),
        )

    def _path(self, ns: int, xy: np.ndarray) -> Any:
        T = self.ts.types
        d = np.diff(xy, axis=0)
        yaw = np.arctan2(d[:, 1], d[:, 0]) if len(d) else np.zeros(0)
        yaw = np.append(yaw, yaw[-1] if len(yaw) else 0.0)
        poses = [
            T["geometry_msgs/msg/PoseStamped"](
                header=self._header(ns, layout.MAP), pose=self._pose(float(p[0]), float(p[1]), a)
            )
            for p, a in zip(xy, yaw.tolist(), strict=True)
        ]
        return T["nav_msgs/msg/Path"](header=self._header(ns, layout.MAP), poses=poses)


def _xy(value: Any, ndim: int) -> np.ndarray | None:
    """A list of positions `(..., 2)` with `ndim` dimensions, or None (missing, odd, not finite)."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return None
    if arr.ndim != ndim or arr.shape[-1] != 2 or arr.size == 0 or not np.isfinite(arr).all():
        return None
    return arr


def _labels(m: int) -> tuple[str, ...]:
    from agents.icmpc import winding

    return tuple(winding.strategy_label(s) for s in winding.strategies(m))
