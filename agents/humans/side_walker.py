"""`SideWalker`: how a simulated person walks once they know (or do not yet know) their side.

Straight ahead along the first obstacle's axis at the pace of the robot's end, or round every
obstacle on a side as the committed person does (`agents.humans.committed.CommittedHuman`),
never into an obstacle in their lane; the velocity changes by at most the walking
acceleration. The responsive person and the switcher walk this way. Map frame, SI units.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from agents.geometry import stick_pose_scalar
from agents.humans.carrying import limit_accel, robot_end
from agents.humans.committed import CommittedConfig, CommittedHuman
from agents.humans.foresight import guard_stick
from agents.humans.passing import obstacle_extent
from agents.types import Observation

if TYPE_CHECKING:
    from scenes.model import Obstacle, Scene

__all__ = ["SideWalker", "first_obstacle_axis"]

UNDECIDED_MIN_SPEED = 0.1  # m/s, an undecided person still edges forward at this speed
LANE_MARGIN = 0.05  # m, extra room the person keeps from an obstacle ahead
GUARD_TIME = 0.5  # s, the person slows so as to stop LANE_MARGIN short within about this
CROSS_DISTANCE = 1.5  # m, closer than this a person still to cross to their side hangs back
ROBOT_MOVING = 0.05  # m/s, base speed above which the person counts the robot as moving


def first_obstacle_axis(scene: Scene, x: float, y: float) -> tuple[float, float, float, float]:
    """(o_x, o_y, along_x, along_y) of the obstacle nearest (x, y): its centre (m) and the unit
    direction from it to the goal. The LEFT side is R(+90°)·along = (−along_y, along_x)."""
    if not scene.obstacles:
        gx, gy = scene.goal
        n = math.hypot(gx - x, gy - y) or 1.0
        return gx, gy, (gx - x) / n, (gy - y) / n
    ob = min(scene.obstacles, key=lambda o: math.hypot(o.centre[0] - x, o.centre[1] - y))
    ox, oy = ob.centre
    gx, gy = scene.goal
    n = math.hypot(gx - ox, gy - oy) or 1.0
    return ox, oy, (gx - ox) / n, (gy - oy) / n


def _lane(scene: Scene, ob: Obstacle) -> tuple[float, float, float, float, float]:
    """(o_x, o_y, along_x, along_y, reach) of an obstacle's lane: its centre (m), the unit
    direction from it to the goal, and the half-width of the lane a person walking into it
    must keep out of (its extent, the person's radius and `LANE_MARGIN`), m."""
    ox, oy = ob.centre
    gx, gy = scene.goal
    n = math.hypot(gx - ox, gy - oy) or 1.0
    reach = obstacle_extent(ob) + scene.person_radius + LANE_MARGIN
    return ox, oy, (gx - ox) / n, (gy - oy) / n, reach


class SideWalker:
    """Walks straight ahead or around the obstacles on one side, with the committed person's
    path-following and pacing; the velocity it returns changes by at most `max_accel`.

    Args:
        walk: the committed person's walking settings.
    """

    def __init__(self, walk: CommittedConfig | None = None) -> None:
        self.walk = walk or CommittedConfig()
        self.sides = {s: CommittedHuman(s, self.walk, yielding=False) for s in ("left", "right")}
        self.axis = (0.0, 0.0, 0.0, -1.0)
        self.cmd = (0.0, 0.0)
        self._t = 0.0
        self.scene: Scene | None = None
        # each obstacle's lane: centre (m), unit axis to the goal, half-width (m), made at reset
        self._lanes: list[tuple[float, float, float, float, float]] = []

    def reset(self, scene: Scene, start: str, rng: np.random.Generator) -> None:
        """Plan both sides from the start; find the first obstacle's axis."""
        self.scene = scene
        for person in self.sides.values():
            person.reset(scene, start, rng)
        st = scene.start(start)
        sx, sy, _ = stick_pose_scalar(
            st.tf_map_robot, scene.wrist_xy, st.wrist_yaw, scene.stick_length
        )
        self.axis = first_obstacle_axis(scene, sx, sy)
        self._lanes = [_lane(scene, ob) for ob in scene.obstacles]
        self.cmd, self._t = (0.0, 0.0), 0.0

    def guard(
        self, obs: Observation, vx: float, vy: float, side: str | None = None
    ) -> tuple[float, float]:
        """Do not walk into an obstacle. Behind an obstacle and in its lane (laterally within
        its extent plus the body and `LANE_MARGIN`) the speed toward it is limited so that the
        person stops `LANE_MARGIN` short. With a side chosen, a person who still has to cross
        to that side does not advance at all within `CROSS_DISTANCE` of the obstacle while
        the robot moves: they hang back and let the stick swing round until they are out on
        their side (when the robot stops, they walk on rather than wait for ever). Only the
        component toward the obstacle is limited; the sideways part of the step is kept."""
        sc = self.scene
        if sc is None:
            return vx, vy
        hx, hy, _ = obs.tf_map_human
        sign = 0.0 if side is None else (1.0 if side == "left" else -1.0)
        moving = abs(obs.v_robot[0]) > ROBOT_MOVING
        for ox, oy, ax, ay, reach in self._lanes:
            behind = -((hx - ox) * ax + (hy - oy) * ay)
            lateral = -ay * (hx - ox) + ax * (hy - oy)
            if behind <= 0.0:
                continue
            if sign and sign * lateral < reach and behind < CROSS_DISTANCE and moving:
                limit = 0.0
            elif abs(lateral) < reach:
                limit = max(0.0, (behind - reach) / GUARD_TIME)
            else:
                continue
            along = vx * ax + vy * ay
            if along > limit:
                vx, vy = vx - (along - limit) * ax, vy - (along - limit) * ay
        return vx, vy

    def stick_xy(self, obs: Observation) -> tuple[float, float]:
        """The stick centre (m) seen from the observation, as the robot computes it."""
        sc = self.scene
        assert sc is not None, "SideWalker used before reset()"
        x, y, _ = stick_pose_scalar(obs.tf_map_robot, sc.wrist_xy, obs.wrist_yaw, sc.stick_length)
        return x, y

    def distance_to_obstacle(self, x: float, y: float) -> float:
        """How far (m) the point (x, y) is behind the first obstacle along its axis (< 0: past)."""
        ox, oy, ax, ay = self.axis
        return -((x - ox) * ax + (y - oy) * ay)

    def lateral(self, vx: float, vy: float) -> float:
        """Component of a vector along the LEFT direction of the first obstacle's axis."""
        _, _, ax, ay = self.axis
        return -ay * vx + ax * vy

    def wrist_speed(self, obs: Observation, ax: float, ay: float) -> float:
        """Speed (m/s) of the robot's end of the stick along the unit direction (ax, ay)."""
        sc = self.scene
        assert sc is not None
        _, _, vx, vy = robot_end(obs, sc.wrist_xy)
        return vx * ax + vy * ay

    def command(
        self, obs: Observation, side: str | None, undecided_speed: float = math.inf
    ) -> tuple[float, float]:
        """The walking velocity (m/s, map): around `side`, or straight ahead when None.

        Straight ahead is along the first obstacle's axis at the pace of the robot's end
        along it (at least `UNDECIDED_MIN_SPEED`, at most the preferred speed): an undecided
        person keeps with their partner rather than swinging the stick around the wrist.
        """
        if side is None and self.scene is not None and self.scene.obstacles:
            _, _, ax, ay = self.axis
            sc, body = self.scene, self.scene.person_radius
            wrist = robot_end(obs, sc.wrist_xy)
            along = wrist[2] * ax + wrist[3] * ay  # the robot's end's speed along the axis
            speed = min(max(along, UNDECIDED_MIN_SPEED), self.walk.preferred_speed, undecided_speed)
            tx, ty = speed * ax, speed * ay
            hx, hy, _ = obs.tf_map_human
            passes = self.sides["left"].passes
            tx, ty, _ = guard_stick(self.walk, passes, wrist, hx, hy, tx, ty, body)
        else:
            tx, ty = self.sides[side or "left"].velocity(obs)
        tx, ty = self.guard(obs, tx, ty, side)
        dt = max(0.0, obs.t - self._t)
        self._t = obs.t
        self.cmd = limit_accel(self.cmd, (tx, ty), self.walk.max_accel, dt)
        return self.cmd
