"""Motion capture: tracked bodies by name, with receive times, velocities and yaw-flip rejection.

A `PoseSource` gives the latest planar pose of each tracked rigid body (map frame) with the
time it was received on the driver's clock, a velocity estimated by a finite difference over a
window (the study used 0.1 s, i.e. 10 Hz), and the count of rejected yaw flips. `TrackedBodies`
holds that logic for any transport; `NatNetSource` (agents.stretch.natnet) feeds it from an
OptiTrack Motive stream, `agents.stretch.fake.FakeLab` from a simulated lab. A VRPN or ROS 2
bridge would be another feeder of `TrackedBodies`.

Helmet yaw flips: a rigid body with a nearly symmetric marker set is sometimes solved turned by
about pi. No head turns by more than pi - `flip_tolerance` between two frames `flip_max_gap`
apart or less, so such a jump toggles a correction of pi on the body instead of being taken as
motion; the correction toggles back when the solver flips back. Positions are unaffected.

`TrackedPerson` turns a pose source into a `HumanInput`: a tracked person drives the simulator.
"""

from __future__ import annotations

import math
import threading
from collections import deque
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np

from agents.config import ConfigError
from agents.geometry import wrap_scalar
from agents.stretch.clock import Clock, MonotonicClock
from agents.types import HumanCommand, Observation

if TYPE_CHECKING:
    from scenes.model import Scene


class MocapError(RuntimeError):
    """Motion capture cannot be used (no server, a missing body, a bad URL)."""


class MocapUrlError(MocapError, ConfigError):
    """A pose-source URL that cannot be used (a user error: one line, exit code 2)."""


@dataclass(frozen=True, slots=True)
class MocapConfig:
    """Motion-capture settings (section `mocap`).

    Attributes:
        robot_body, human_body: rigid body names (or numeric ids) in the capture system.
        velocity_window: finite-difference window of the velocity estimate, s.
        flip_tolerance: a yaw jump within this of pi between close frames is a flip, rad.
        flip_max_gap: frames further apart than this are never judged as flips, s.
        up_axis: "y" (Motive's default: the floor is x, -z) or "z" (the floor is x, y).
        tf_map_mocap: pose of the capture frame's floor projection in the map, (m, m, rad).
        ready_timeout: how long to wait for the server and the bodies at start, s.
    """

    robot_body: str = "robot"
    human_body: str = "human"
    velocity_window: float = 0.1  # s
    flip_tolerance: float = 0.6  # rad
    flip_max_gap: float = 0.25  # s
    up_axis: str = "y"
    tf_map_mocap: tuple[float, float, float] = (0.0, 0.0, 0.0)  # m, m, rad
    ready_timeout: float = 5.0  # s

    def __post_init__(self) -> None:
        if self.up_axis not in ("y", "z"):
            raise ValueError(f"up_axis: expected 'y' or 'z', got {self.up_axis!r}")
        for name in ("velocity_window", "flip_max_gap", "ready_timeout"):
            if not getattr(self, name) > 0:
                raise ValueError(
                    f"{name}: expected a positive time in s, got {getattr(self, name)}"
                )
        if not 0 < self.flip_tolerance < math.pi / 2:
            raise ValueError(f"flip_tolerance: expected 0 < rad < pi/2, got {self.flip_tolerance}")


@dataclass(frozen=True, slots=True)
class BodyPose:
    """One tracked body's latest state, map frame.

    Attributes:
        name: body name. x, y: m. yaw: rad, flips corrected. vx, vy: windowed velocity, m/s.
        t_frame: the capture system's time of the frame, s. t_recv: receive time, driver clock, s.
        flips: yaw flips rejected so far. frames: frames accepted so far.
    """

    name: str
    x: float
    y: float
    yaw: float
    vx: float
    vy: float
    t_frame: float
    t_recv: float
    flips: int
    frames: int


class PoseSource(Protocol):
    """Tracked bodies by name; `start` connects, `close` releases."""

    clock: Clock

    def start(self) -> None: ...

    def pose(self, name: str) -> BodyPose | None: ...

    def names(self) -> tuple[str, ...]: ...

    def close(self) -> None: ...


@dataclass
class _Track:
    history: deque[tuple[float, float, float]]  # (t_frame, x, y)
    yaw: float = 0.0
    flipped: bool = False
    flips: int = 0
    frames: int = 0
    t_recv: float = -math.inf


class TrackedBodies:
    """The transport-independent part of a pose source (thread-safe `ingest` and `pose`)."""

    def __init__(self, clock: Clock | None = None, config: MocapConfig | None = None) -> None:
        self.clock = clock or MonotonicClock()
        self.config = config or MocapConfig()
        self._tracks: dict[str, _Track] = {}
        self._lock = threading.Lock()

    def start(self) -> None:
        """Nothing to connect: fed by `ingest`."""

    def close(self) -> None:
        """Nothing to release."""

    def ingest(self, name: str, t_frame: float, x: float, y: float, yaw: float) -> bool:
        """Take one frame of body `name` (map frame, m and rad; `t_frame` in s).

        Returns False when the frame is not newer than the last one of that body (dropped).
        """
        x, y, yaw, t_frame = float(x), float(y), float(yaw), float(t_frame)
        if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(yaw)):
            return False
        t_recv = self.clock.now()
        with self._lock:
            tr = self._tracks.get(name)
            if tr is None:
                tr = self._tracks[name] = _Track(deque(maxlen=1024))
            elif tr.history and t_frame <= tr.history[-1][0]:
                return False
            raw = wrap_scalar(yaw + (math.pi if tr.flipped else 0.0))
            if tr.history:
                gap = t_frame - tr.history[-1][0]
                jump = abs(wrap_scalar(raw - tr.yaw))
                if gap <= self.config.flip_max_gap and jump > math.pi - self.config.flip_tolerance:
                    tr.flipped, tr.flips = not tr.flipped, tr.flips + 1
                    raw = wrap_scalar(raw + math.pi)
            tr.yaw, tr.t_recv, tr.frames = raw, t_recv, tr.frames + 1
            tr.history.append((t_frame, x, y))
            horizon = t_frame - 4.0 * self.config.velocity_window
            while len(tr.history) > 2 and tr.history[1][0] < horizon:
                tr.history.popleft()
            return True

    def pose(self, name: str) -> BodyPose | None:
        """The latest state of `name`, or None when it was never seen."""
        with self._lock:
            tr = self._tracks.get(name)
            if tr is None or not tr.history:
                return None
            t, x, y = tr.history[-1]
            vx = vy = 0.0
            target = t - self.config.velocity_window
            ref = tr.history[0]
            for sample in reversed(tr.history):
                if sample[0] <= target + 1e-9:
                    ref = sample
                    break
            if t > ref[0]:
                vx, vy = (x - ref[1]) / (t - ref[0]), (y - ref[2]) / (t - ref[0])
            return BodyPose(name, x, y, tr.yaw, vx, vy, t, tr.t_recv, tr.flips, tr.frames)

    def age(self, name: str) -> float:
        """Seconds since `name` was last received (inf when never)."""
        with self._lock:
            tr = self._tracks.get(name)
            return math.inf if tr is None else self.clock.now() - tr.t_recv

    def names(self) -> tuple[str, ...]:
        """The bodies seen so far."""
        with self._lock:
            return tuple(self._tracks)


def planar_pose(
    pos: tuple[float, float, float],
    quat_xyzw: tuple[float, float, float, float],
    config: MocapConfig,
) -> tuple[float, float, float]:
    """Map-frame (x m, y m, yaw rad) of a capture pose: position and quaternion (x, y, z, w).

    The yaw is the heading of the body's +x axis projected on the floor.
    """
    qx, qy, qz, qw = quat_xyzw
    # body +x axis rotated by q: first column of the rotation matrix
    fx, fy, fz = 1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy + qw * qz), 2 * (qx * qz - qw * qy)
    if config.up_axis == "y":
        px, py, hx, hy = pos[0], -pos[2], fx, -fz
    else:
        px, py, hx, hy = pos[0], pos[1], fx, fy
    ox, oy, oth = config.tf_map_mocap
    c, s = math.cos(oth), math.sin(oth)
    yaw = math.atan2(hy, hx) if hx * hx + hy * hy > 1e-12 else 0.0
    return ox + c * px - s * py, oy + s * px + c * py, wrap_scalar(yaw + oth)


class TrackedPerson:
    """A `HumanInput` that walks the simulated person at a tracked person's velocity."""

    name = "tracked"

    def __init__(self, source: PoseSource, body: str = "human", max_age: float = 0.2) -> None:
        self.source, self.body, self.max_age = source, body, max_age
        self._started = False

    def reset(self, scene: Scene, start: str, rng: np.random.Generator) -> None:
        """Connect the source (once)."""
        if not self._started:
            self.source.start()
            self._started = True

    def read(self, obs: Observation) -> HumanCommand:
        """The tracked velocity, or standing still when the body is lost or stale."""
        p = self.source.pose(self.body)
        if p is None or self.source.clock.now() - p.t_recv > self.max_age:
            return HumanCommand()
        return HumanCommand(p.vx, p.vy)
