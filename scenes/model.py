"""Scene description: workspace, obstacles, goal, stick, robot arm and start configurations.

Frozen dataclasses in SI units, map frame, y up. Scenes are read from TOML by `scenes.loader`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from scenes.toml_table import TableError, did_you_mean

Vec2 = tuple[float, float]
# rad, the Stretch wrist yaw range (-85.5 to 256.5 deg; 0 along the arm, CCW seen from above)
STRETCH_WRIST_YAW_LIMITS: Vec2 = (math.radians(-85.5), math.radians(256.5))
# m, the Stretch base footprint along its heading and across it (the defaults of a scene's bodies)
STRETCH_BASE_SIZE: Vec2 = (0.34, 0.33)
PERSON_RADIUS = 0.2  # m, the person's body: a circle about the hand end of the stick


class SceneError(TableError):
    """A scene that cannot be used: `source: key: expected ..., got ...`.

    Attributes:
        source: the file (or the scene name when built in code).
        key: the key path inside it, e.g. `obstacles[0].size` or `starts.side.robot`.
    """


class UnknownStartError(SceneError, KeyError):
    """`Scene.start(name)` with a name the scene does not have (also a KeyError)."""


@dataclass(frozen=True, slots=True)
class Workspace:
    """The marked floor area, m. `walls` puts solid walls on its boundary."""

    x_min: float
    x_max: float
    y_min: float
    y_max: float
    walls: bool = False

    def contains(self, x: float, y: float) -> bool:
        """True when (x, y) is inside or on the boundary."""
        return self.x_min <= x <= self.x_max and self.y_min <= y <= self.y_max


@dataclass(frozen=True, slots=True)
class Obstacle:
    """A static obstacle. `kind` is "box" (size, angle), "circle" (radius) or "polygon".

    Attributes:
        kind: "box", "circle" or "polygon".
        centre: reference point used by the strategy inference, m (polygon: its centroid).
        size: box width and height, m.
        angle: box rotation, rad CCW.
        radius: circle radius, m.
        vertices: polygon vertices in the map, CCW, m.
    """

    kind: str
    centre: Vec2
    size: Vec2 = (0.0, 0.0)
    angle: float = 0.0
    radius: float = 0.0
    vertices: tuple[Vec2, ...] = ()

    def outline(self) -> tuple[Vec2, ...]:
        """Map-frame vertices of a box or polygon (CCW); empty for a circle."""
        if self.kind == "polygon":
            return self.vertices
        if self.kind == "box":
            hw, hh = 0.5 * self.size[0], 0.5 * self.size[1]
            c, s = math.cos(self.angle), math.sin(self.angle)
            cx, cy = self.centre
            corners = ((-hw, -hh), (hw, -hh), (hw, hh), (-hw, hh))
            return tuple((cx + c * x - s * y, cy + s * x + c * y) for x, y in corners)
        return ()

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Distance (m) from points `(..., 2)` to the obstacle's surface; 0 inside."""
        p = np.asarray(points, dtype=float)
        if self.kind == "circle":
            d = np.hypot(p[..., 0] - self.centre[0], p[..., 1] - self.centre[1]) - self.radius
            return np.maximum(d, 0.0)
        return _polygon_distance(p, np.asarray(self.outline(), dtype=float))


def _polygon_distance(p: np.ndarray, verts: np.ndarray) -> np.ndarray:
    """Distance from points `(..., 2)` to a convex-or-not polygon `(n, 2)`; 0 inside."""
    a = verts
    b = np.roll(verts, -1, axis=0)
    ab = b - a
    ap = p[..., None, :] - a
    t = np.clip(np.sum(ap * ab, axis=-1) / np.maximum(np.sum(ab * ab, axis=-1), 1e-300), 0, 1)
    closest = a + t[..., None] * ab
    d = np.min(np.linalg.norm(p[..., None, :] - closest, axis=-1), axis=-1)
    # even-odd rule for inside
    yi, yj = a[:, 1], b[:, 1]
    px, py = p[..., None, 0], p[..., None, 1]
    crosses = ((yi > py) != (yj > py)) & (
        px < (b[:, 0] - a[:, 0]) * (py - yi) / np.where(yj - yi == 0, 1e-300, yj - yi) + a[:, 0]
    )
    inside = np.count_nonzero(crosses, axis=-1) % 2 == 1
    return np.where(inside, 0.0, d)


@dataclass(frozen=True, slots=True)
class Wall:
    """A solid wall segment from `a` to `b`, `thickness` m thick."""

    a: Vec2
    b: Vec2
    thickness: float = 0.05

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Distance (m) from points `(..., 2)` to the wall's surface; 0 inside."""
        p = np.asarray(points, dtype=float)
        a, b = np.asarray(self.a, dtype=float), np.asarray(self.b, dtype=float)
        ab = b - a
        t = np.clip(np.sum((p - a) * ab, axis=-1) / max(float(ab @ ab), 1e-300), 0.0, 1.0)
        d = np.linalg.norm(p - (a + t[..., None] * ab), axis=-1) - 0.5 * self.thickness
        return np.maximum(d, 0.0)


@dataclass(frozen=True, slots=True)
class Start:
    """A start configuration: the robot base pose and wrist yaw; the person holds the far end.

    Attributes:
        name: e.g. "side", "behind", "front".
        tf_map_robot: base pose (m, m, rad).
        wrist_yaw: rad, 0 = stick along the arm.
        human_heading: the person's initial heading, rad (default: facing the goal).
        description: what a participant would be told.
    """

    name: str
    tf_map_robot: tuple[float, float, float]
    wrist_yaw: float
    human_heading: float | None = None
    description: str = ""


@dataclass(frozen=True, slots=True)
class Scene:
    """Everything the world and the agents need to know about a task.

    Attributes:
        name: scene name (the TOML file's stem).
        description: one line for `main.py scenes`.
        workspace: the floor area; leaving it with the stick ends a trial.
        obstacles: static obstacles.
        walls: extra wall segments (besides workspace walls when `workspace.walls`).
        goal: goal point, m.
        goal_radius: success when any point of the stick comes this close, m.
        stick_length: m. stick_mass: kg.
        wrist_xy: wrist position in the robot base frame while carrying, m.
        lift_height: carrying height of the lift, m. arm_extension: arm extension, m (robot only).
        wrist_yaw_limits: (min, max) of the free wrist's yaw joint, rad (0: along the arm); a
            range wider than a turn is a wrist without stops.
        base_size: the robot base's footprint, along its heading and across it, m.
        robot_model: the Stretch model the scene names (`[robot] model`, e.g. "RE2"; "" none).
        person_radius: the person's body, a circle about the hand end of the stick, m.
        starts: named start configurations, in their study order.
        source: the file the scene was read from ("" when built in code).
    """

    name: str
    description: str
    workspace: Workspace
    obstacles: tuple[Obstacle, ...]
    goal: Vec2
    goal_radius: float
    stick_length: float
    stick_mass: float
    wrist_xy: Vec2
    lift_height: float
    arm_extension: float
    starts: tuple[Start, ...]
    walls: tuple[Wall, ...] = ()
    source: str = ""
    wrist_yaw_limits: Vec2 = STRETCH_WRIST_YAW_LIMITS
    base_size: Vec2 = STRETCH_BASE_SIZE
    person_radius: float = PERSON_RADIUS
    robot_model: str = ""

    def start(self, name: str) -> Start:
        """The start configuration called `name`.

        Raises:
            UnknownStartError: (a SceneError and a KeyError) naming the valid starts.
        """
        for s in self.starts:
            if s.name == name:
                return s
        raise UnknownStartError(
            self.source or self.name,
            "starts",
            f"one of the starts {', '.join(self.start_names)}",
            name,
            did_you_mean(name, self.start_names),
        )

    @property
    def start_names(self) -> tuple[str, ...]:
        """Names of the start configurations, in order."""
        return tuple(s.name for s in self.starts)

    def obstacle_centres(self) -> np.ndarray:
        """`(m, 2)` obstacle reference points, m."""
        return np.array([o.centre for o in self.obstacles], dtype=float).reshape(-1, 2)
