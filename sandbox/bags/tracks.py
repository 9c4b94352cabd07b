"""The signals of a bag as time series, and the check that it is in the study's layout.

`Tracks.of(contents)` turns the messages into arrays sorted by header stamp (ns): the three
transforms (x, y, yaw; headings overwritten at jumps as the released analysis does), the
command, odometry, the person's velocity, and this project's extras when present. Messages
without a header (the runstop, the belief, JSON) are placed on the stamps' clock by the median
offset between the stamps and the log times of the map → base_link transforms, so a bag whose
publishers and recorder used clocks of different origins reads the same as one with a single
clock. `at(track, ticks)` picks, for every tick, the latest sample stamped at or before it.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sandbox.bags import BagError, layout
from sandbox.bags.reading import BagContents

HEADING_JUMP = 0.5  # rad: the released analysis keeps the previous heading past such a jump
POSTERIOR_LINE = re.compile(r"p\(\s*(\w+)\s*\|\s*state,\s*actions\)\s*=\s*([-+0-9.eE]+)")
WANTED = {
    **layout.STUDY_TOPICS,
    **layout.ALGORITHM_TOPICS,
    **{
        t: layout.EXTRA_TOPICS[t]
        for t in (
            layout.JOINTS,
            layout.HUMAN_CMD,
            layout.AGENT,
            layout.EVENTS,
            layout.OUTCOME,
            layout.META,
        )
    },
}


def _frame(pair: tuple[str, str]) -> str:
    return f"{pair[0]} → {pair[1]}"


@dataclass
class Track:
    """Samples sorted by stamp: `ns` (n,) int64 and `v` (n, k) float (or a list of objects)."""

    ns: np.ndarray
    v: Any

    def __len__(self) -> int:
        return len(self.ns)


def at(track: Track, ticks: np.ndarray) -> np.ndarray:
    """Index (m,) of the latest sample stamped at or before each tick (ns); -1 before the first."""
    return np.searchsorted(track.ns, ticks, side="right") - 1


def steady_headings(yaw: np.ndarray, max_jump: float = HEADING_JUMP) -> tuple[np.ndarray, int]:
    """Headings (n,) rad with each jump over `max_jump` from the previous kept heading replaced
    by that heading (the released analysis' fix for motion-capture flips), and the count.

    The jump is measured on the wrapped difference, so a heading crossing ±pi is not a jump.
    """
    out = np.array(yaw, dtype=float)
    n = 0
    for i in range(1, len(out)):
        d = (out[i] - out[i - 1] + math.pi) % (2 * math.pi) - math.pi
        if abs(d) > max_jump:
            out[i] = out[i - 1]
            n += 1
    return out, n


def _sorted(ns: list[int], rows: list[Any], numeric: bool = True) -> Track:
    order = np.argsort(np.asarray(ns, dtype=np.int64), kind="stable")
    stamps = np.asarray(ns, dtype=np.int64)[order]
    if numeric:
        return Track(stamps, np.asarray(rows, dtype=float).reshape(len(rows), -1)[order])
    return Track(stamps, [rows[i] for i in order])


def _stamp(header: Any) -> int:
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


@dataclass
class Tracks:
    """Every signal the importer reads, on the stamps' clock (ns)."""

    contents: BagContents
    tf: dict[tuple[str, str], Track]  # (x, y, yaw)
    tf_log: np.ndarray  # log ns of the map → base_link samples
    cmd: Track  # (v, omega)
    odom: Track  # (v, omega)
    human_v: Track  # (vx, vy)
    runstop: Track  # (1 or 0,) on the log clock moved onto the stamps' clock
    offset_ns: int  # stamps minus log times (median over map → base_link)
    heading_jumps: dict[str, int]
    joints: Track | None = None  # (wrist yaw,)
    human_cmd: Track | None = None  # (vx, vy)
    agent: Track | None = None  # dicts, by log time + offset
    pmf: Track | None = None  # posterior lists, by log time + offset
    vrnn: Track | None = None  # (T, 2) arrays
    events: list[tuple[int, int, int, str, str]] = field(default_factory=list)
    outcome: dict[str, Any] | None = None
    meta: dict[str, Any] | None = None

    @classmethod
    def of(cls, contents: BagContents) -> Tracks:
        """Check the layout and read the signals; BagError names the first thing missing."""
        check_layout(contents)
        msgs = contents.messages
        # this project's bags hold what its driver already cleaned (agents/stretch/mocap.py)
        tf, tf_log, jumps = _transforms(contents, steady=not msgs.get(layout.META))
        offset = int(np.median(tf[layout.TF_ROBOT].ns - tf_log)) if len(tf_log) else 0
        runstop = _unstamped(msgs, layout.RUNSTOP, offset, lambda m: (float(bool(m.data)),), True)
        assert runstop is not None  # check_layout: the topic has messages
        out = cls(
            contents,
            tf,
            tf_log,
            _twist(msgs, layout.CMD_VEL),
            _twist(msgs, layout.ODOM, odom=True),
            _twist(msgs, layout.HUMAN_TWIST, True),
            runstop,
            offset,
            jumps,
        )
        out._extras()
        return out

    def _extras(self) -> None:
        """The belief topics of the study and this project's extras, where the bag has them."""
        msgs, offset = self.contents.messages, self.offset_ns
        if msgs.get(layout.HUMAN_CMD):
            self.human_cmd = _twist(msgs, layout.HUMAN_CMD, planar=True)
        self.joints = _joints(msgs.get(layout.JOINTS, []))
        self.agent = _unstamped(msgs, layout.AGENT, offset, lambda m: json.loads(m.data))
        self.pmf = _unstamped(msgs, layout.PMF, offset, lambda m: parse_pmf(m.data))
        if self.pmf is not None and not any(p for p in self.pmf.v):
            self.pmf = None
        if msgs.get(layout.VRNN_PATH):
            got = msgs[layout.VRNN_PATH]
            paths = [
                np.array([(p.pose.position.x, p.pose.position.y) for p in m.poses]) for _, m in got
            ]
            self.vrnn = _sorted([_stamp(m.header) for _, m in got], paths, numeric=False)
        self.events = sorted(
            (
                log + offset,
                m.line,
                int(m.stamp.sec) * 1_000_000_000 + int(m.stamp.nanosec),
                m.name,
                m.msg,
            )
            for log, m in msgs.get(layout.EVENTS, [])
        )
        if msgs.get(layout.OUTCOME):
            self.outcome = json.loads(msgs[layout.OUTCOME][-1][1].data)
        if msgs.get(layout.META):
            self.meta = json.loads(msgs[layout.META][0][1].data)


def _twist(
    msgs: dict[str, list[tuple[int, Any]]], topic: str, planar: bool = False, odom: bool = False
) -> Track:
    """A twist topic by stamp: (linear.x, linear.y) when `planar`, else (linear.x, angular.z)."""
    ns, rows = [], []
    for _, m in msgs.get(topic, []):
        tw = m.twist.twist if odom else m.twist
        ns.append(_stamp(m.header))
        rows.append((tw.linear.x, tw.linear.y) if planar else (tw.linear.x, tw.angular.z))
    return _sorted(ns, rows)


def _unstamped(
    msgs: dict[str, list[tuple[int, Any]]],
    topic: str,
    offset: int,
    value: Callable[[Any], Any],
    numeric: bool = False,
) -> Track | None:
    """A topic without a header, by log time moved onto the stamps' clock; None when empty."""
    got = msgs.get(topic)
    if not got:
        return None
    return _sorted([log + offset for log, _ in got], [value(m) for _, m in got], numeric)


def check_layout(contents: BagContents) -> None:
    """BagError naming the first study topic or frame the bag lacks (or has with another type)."""
    bag, topics = contents.path, contents.topics
    expected = ", ".join(layout.STUDY_TOPICS)
    for topic, msgtype in layout.STUDY_TOPICS.items():
        if topic not in topics:
            raise BagError(f"{bag}: no {topic} ({msgtype}); expected the study's topics {expected}")
        if topics[topic] != msgtype:
            raise BagError(f"{bag}: {topic} is {topics[topic]}; expected {msgtype}")
        if not contents.messages.get(topic):
            raise BagError(f"{bag}: {topic} has no messages; expected the study's layout")
    seen = {
        (tf.header.frame_id.lstrip("/"), tf.child_frame_id.lstrip("/"))
        for _, m in contents.messages[layout.TF]
        for tf in m.transforms
    }
    frames = ", ".join(_frame(f) for f in layout.STUDY_FRAMES)
    for pair in layout.STUDY_FRAMES:
        if pair not in seen:
            raise BagError(f"{bag}: /tf has no {_frame(pair)} transform; expected {frames}")


def _transforms(
    contents: BagContents, steady: bool
) -> tuple[dict[tuple[str, str], Track], np.ndarray, dict[str, int]]:
    """The three study transforms as tracks of (x, y, yaw), one per stamp; with `steady`, heading
    jumps overwritten (`steady_headings`)."""
    rows: dict[tuple[str, str], list[tuple[int, int, float, float, float]]] = {
        f: [] for f in layout.STUDY_FRAMES
    }
    for log, m in contents.messages[layout.TF]:
        for tf in m.transforms:
            pair = (tf.header.frame_id.lstrip("/"), tf.child_frame_id.lstrip("/"))
            if pair in rows:
                tr, q = tf.transform.translation, tf.transform.rotation
                yaw = layout.quaternion_yaw(q.z, q.w)
                rows[pair].append((_stamp(tf.header), log, tr.x, tr.y, yaw))
    tracks: dict[tuple[str, str], Track] = {}
    jumps: dict[str, int] = {}
    tf_log = np.zeros(0, dtype=np.int64)
    for pair, got in rows.items():
        arr = sorted(got, key=lambda r: r[0])
        # one sample per stamp: the last one logged
        keep = [r for k, r in enumerate(arr) if k + 1 == len(arr) or arr[k + 1][0] != r[0]]
        ns = np.array([r[0] for r in keep], dtype=np.int64)
        v = np.array([r[2:] for r in keep], dtype=float).reshape(-1, 3)
        if steady:
            v[:, 2], jumps[_frame(pair)] = steady_headings(v[:, 2])
        tracks[pair] = Track(ns, v)
        if pair == layout.TF_ROBOT:
            tf_log = np.array([r[1] for r in keep], dtype=np.int64)
    return tracks, tf_log, jumps


def _joints(got: list[tuple[int, Any]]) -> Track | None:
    ns, rows = [], []
    for _, m in got:
        names = list(m.name)
        if layout.WRIST_JOINT in names and len(m.position) > names.index(layout.WRIST_JOINT):
            ns.append(_stamp(m.header))
            rows.append((float(m.position[names.index(layout.WRIST_JOINT)]),))
    return _sorted(ns, rows) if rows else None


def parse_pmf(text: str) -> list[float]:
    """The posterior of a /passing_strategy/pmf message ([] when it has none)."""
    block = text.split("Posterior", 1)[-1] if "Posterior" in text else ""
    return [float(p) for _, p in POSTERIOR_LINE.findall(block)]
