"""The data that crosses the control loop: observations, commands, decisions and ticks.

All values are SI (metres, seconds, radians, newtons) in the map frame (right-handed, y up),
unless a name says otherwise. Poses are `(x, y, theta)` tuples of floats; planar vectors are
`(x, y)` tuples. Plain tuples keep a tick cheap to build and trivially immutable; agents turn
them into numpy arrays where they compute.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import MISSING, dataclass, field, fields
from typing import Any, TypeVar

Pose2 = tuple[float, float, float]
Vec2 = tuple[float, float]

_T = TypeVar("_T")


def _quick_init(cls: type[_T]) -> type[_T]:
    """Give a frozen, slotted dataclass an `__init__` that stores through the slots' own
    setters: the same signature, defaults and result as the generated one, about twice as fast
    (the generated one calls `object.__setattr__` by name for every field, and a few of these
    are built every tick)."""
    params: list[str] = []
    body: list[str] = []
    scope: dict[str, Any] = {}
    for k, f in enumerate(fields(cls)):  # type: ignore[arg-type]
        if f.default_factory is not MISSING:  # not for factory defaults: keep the generated one
            return cls
        scope[f"_set{k}"] = getattr(cls, f.name).__set__
        scope[f"_default{k}"] = f.default
        params.append(f.name if f.default is MISSING else f"{f.name}=_default{k}")
        body.append(f"    _set{k}(self, {f.name})\n")
    exec(f"def __init__(self, {', '.join(params)}):\n{''.join(body)}", scope)
    init = scope["__init__"]
    init.__qualname__, init.__doc__ = f"{cls.__qualname__}.__init__", cls.__init__.__doc__
    cls.__init__ = init  # type: ignore[method-assign]
    return cls


OUTCOMES = ("goal", "collision", "out_of_bounds", "dropped", "timeout", "aborted", "error")


@_quick_init
@dataclass(frozen=True, slots=True)
class Observation:
    """What a Stretch plus a motion-capture rig measures at one tick.

    Attributes:
        t: time since the episode started, s (from the tick counter, never the wall clock).
        tf_map_robot: robot base pose in the map from motion capture, (m, m, rad).
        v_robot: base odometry (v m/s forward, omega rad/s CCW), as last reported.
        wrist_yaw: wrist yaw joint angle, rad; 0 means the stick leaves along the arm.
        tf_map_human: the person's tracked pose (x, y in m; heading in rad).
        v_map_human: the person's velocity in the map from motion capture, m/s.
        odom_age: time since the odometry sample in `v_robot` was taken, s.
        mocap_age: time since the motion-capture poses were taken, s.
    """

    t: float
    tf_map_robot: Pose2
    v_robot: Vec2
    wrist_yaw: float
    tf_map_human: Pose2
    v_map_human: Vec2
    odom_age: float = 0.0
    mocap_age: float = 0.0

    def as_row(self) -> list[float]:
        """The observation as a flat list in `OBSERVATION_COLUMNS` order."""
        r, h = self.tf_map_robot, self.tf_map_human
        return [
            r[0],
            r[1],
            r[2],
            self.v_robot[0],
            self.v_robot[1],
            self.wrist_yaw,
            h[0],
            h[1],
            h[2],
            self.v_map_human[0],
            self.v_map_human[1],
            self.odom_age,
            self.mocap_age,
        ]

    @classmethod
    def from_row(cls, t: float, row: list[float]) -> Observation:
        """Inverse of `as_row`."""
        return cls(
            t=t,
            tf_map_robot=(row[0], row[1], row[2]),
            v_robot=(row[3], row[4]),
            wrist_yaw=row[5],
            tf_map_human=(row[6], row[7], row[8]),
            v_map_human=(row[9], row[10]),
            odom_age=row[11],
            mocap_age=row[12],
        )


OBSERVATION_COLUMNS = (
    "robot_x",
    "robot_y",
    "robot_th",
    "robot_v",
    "robot_w",
    "wrist_yaw",
    "human_x",
    "human_y",
    "human_th",
    "human_vx",
    "human_vy",
    "odom_age",
    "mocap_age",
)


@_quick_init
@dataclass(frozen=True, slots=True)
class RobotCommand:
    """A base velocity command: v forward in m/s, omega CCW in rad/s."""

    v: float = 0.0
    omega: float = 0.0


STOP = RobotCommand(0.0, 0.0)


@_quick_init
@dataclass(frozen=True, slots=True)
class HumanCommand:
    """The planar velocity the person wants to walk at, map frame, m/s."""

    vx: float = 0.0
    vy: float = 0.0


@dataclass(frozen=True, slots=True)
class Decision:
    """An agent's answer to one observation.

    `info` carries what the agent wants shown or recorded (belief, entropy, plan, rollouts,
    cost terms, planning time) as plain floats, tuples or numpy arrays. Agents never draw.
    """

    command: RobotCommand
    info: Mapping[str, Any] = field(default_factory=dict)


@_quick_init
@dataclass(frozen=True, slots=True)
class Event:
    """Something worth recording that happened at time `t` (s): `kind` and a readable `cause`."""

    t: float
    kind: str
    cause: str = ""


@_quick_init
@dataclass(frozen=True, slots=True)
class Outcome:
    """How a trial ended: `kind` is one of `OUTCOMES`; `cause` says why; `t` when, s."""

    kind: str
    cause: str
    t: float

    @property
    def success(self) -> bool:
        """Success is reaching the goal (method.md §6)."""
        return self.kind == "goal"


@_quick_init
@dataclass(frozen=True, slots=True)
class Tick:
    """One tick of the loop, as the recorder and the renderer see it.

    Attributes:
        i: tick index from 0.
        t: time, s.
        obs: the observation the agent saw (or would have seen) at this tick.
        robot_cmd: the command sent to the driver this tick (after the safety layer).
        human_cmd: what the person asked for this tick (simulator or tracked person).
        decided: True when the agent planned at this tick; otherwise the decision was held.
        info: the latest decision's info (held between control ticks).
        truth: ground truth from the driver (stick pose, forces, contacts); never given to agents.
        events: what happened during this tick.
        outcome: set on the last tick of a trial.
    """

    i: int
    t: float
    obs: Observation
    robot_cmd: RobotCommand
    human_cmd: HumanCommand
    decided: bool
    info: Mapping[str, Any]
    truth: Mapping[str, Any]
    events: tuple[Event, ...] = ()
    outcome: Outcome | None = None
