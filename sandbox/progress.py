"""How far a trial got and what held it up: the app's timeout banner and `rollout`'s summary.

`TrialProgress.add(tick, scene)` is called once per tick (O(1) work). It keeps the closest the
stick's centre line came to the goal (the goal test of the world: segment distance, m), the
stops the safety layer has in force (from its `safety_stop` / `safety_resume` events), and the
last `WINDOW_S` seconds of the stick's and the person's motion. `explain()` turns that into one
sentence for a trial that ran out of time: how close the stick got, and what the team was doing
at the end (the robot parked at the goal, held at the workspace edge, the stick resting on a
wrist stop, nobody moving, or still on its way).
"""

from __future__ import annotations

import math
from collections import deque

from agents.geometry import segment_distance, stick_pose_scalar
from agents.types import Tick
from scenes.model import Scene

__all__ = ["TrialProgress", "WINDOW_S"]

WINDOW_S = 5.0  # s of motion judged for "what stopped the team"
STILL_M = 0.1  # m the stick's centre moves in WINDOW_S at most to count as standing still
PARKED_M = 0.3  # m from the goal within which a stopped robot base counts as parked there
STOP_RAD = 0.03  # rad from a wrist yaw stop within which the stick rests on it


class TrialProgress:
    """Closest approach to the goal, the safety stops in force and the recent motion."""

    def __init__(self) -> None:
        self.closest_m = math.inf  # closest the stick's centre line came to the goal, m
        self.closest_t = 0.0  # when, s
        self.last_m = math.inf  # that distance at the last tick, m
        self.goal_radius = 0.0  # m, the scene's
        self.stops: dict[str, str] = {}  # safety stop reason -> its cause, in force now
        self.turning = False  # the geofence turns the robot in place
        self.parked = False  # the planner says it stopped at the goal
        self.near_goal = False  # the robot base within PARKED_M of the goal
        self.on_stop = ""  # "lower" / "upper": the wrist yaw rests on that stop
        self.person_still = False  # the person commanded no motion at the last tick
        self._moves: deque[tuple[float, float, float]] = deque()  # (t s, x m, y m) of the stick

    def add(self, tick: Tick, scene: Scene) -> None:
        """Take in one tick of a trial in `scene`."""
        obs = tick.obs
        ends = tick.truth.get("stick_ends")
        if ends is not None and len(ends) == 4:
            ax, ay, bx, by = (float(v) for v in ends)
        else:  # no ground truth (a robot): the stick from the observed pose and wrist yaw
            x, y, th = stick_pose_scalar(
                obs.tf_map_robot, scene.wrist_xy, obs.wrist_yaw, scene.stick_length
            )
            h = 0.5 * scene.stick_length
            ax, ay = x - h * math.sin(th), y + h * math.cos(th)
            bx, by = x + h * math.sin(th), y - h * math.cos(th)
        gx, gy = scene.goal
        d = segment_distance(ax, ay, bx, by, gx, gy)
        self.last_m, self.goal_radius = d, scene.goal_radius
        if d < self.closest_m:
            self.closest_m, self.closest_t = d, tick.t
        self._moves.append((tick.t, 0.5 * (ax + bx), 0.5 * (ay + by)))
        while self._moves and self._moves[0][0] < tick.t - WINDOW_S:
            self._moves.popleft()
        for e in tick.events:
            if e.kind == "safety_stop":
                reason, _, cause = e.cause.partition(": ")
                self.stops[reason] = cause
            elif e.kind == "safety_resume":
                for reason in e.cause.removeprefix("cleared: ").split(", "):
                    self.stops.pop(reason, None)
            elif e.kind == "geofence_turn":
                self.turning = True
        if tick.decided:
            self.parked = bool(tick.info.get("stopped", False))
            self.turning = self.turning and "geofence" not in self.stops
        rx, ry, _ = obs.tf_map_robot
        self.near_goal = math.hypot(rx - gx, ry - gy) <= PARKED_M
        lo, hi = scene.wrist_yaw_limits
        yaw = obs.wrist_yaw
        self.on_stop = "lower" if yaw <= lo + STOP_RAD else "upper" if yaw >= hi - STOP_RAD else ""
        self.person_still = tick.human_cmd.vx == 0.0 and tick.human_cmd.vy == 0.0

    @property
    def still(self) -> bool:
        """True when the stick's centre moved less than STILL_M over the last WINDOW_S."""
        if len(self._moves) < 2 or self._moves[-1][0] - self._moves[0][0] < WINDOW_S - 0.5:
            return False
        _, x0, y0 = self._moves[0]
        return all(math.hypot(x - x0, y - y0) < STILL_M for _, x, y in self._moves)

    def holdup(self) -> str:
        """What the team was doing at the end, as a phrase ("the robot parked at the goal")."""
        if self.stops:
            reason, cause = next(iter(self.stops.items()))
            if reason == "geofence":
                return f"the geofence held the robot at the workspace edge ({cause})"
            return f"the safety layer stopped the robot ({reason}: {cause})"
        if self.parked and self.near_goal:
            return "the robot parked at the goal and waited for the stick to come in"
        if self.still and self.on_stop:
            return f"the stick rested on the wrist's {self.on_stop} yaw stop and the team stood"
        if self.still:
            who = "the person stood still" if self.person_still else "the team pushed but stood"
            return f"{who} for the last {WINDOW_S:g} s"
        if self.turning:
            return "the robot was turning in place at the workspace edge"
        return "the team was still on its way"

    def explain(self) -> str:
        """One sentence for a timeout: how close the stick got and what held the team up."""
        if not math.isfinite(self.closest_m):
            return "the trial ended before its first tick"
        return (
            f"the stick came within {self.closest_m:.2f} m of the goal at {self.closest_t:.1f} s "
            f"({self.goal_radius:.2f} m needed; {self.last_m:.2f} m at the end); "
            f"{self.holdup()}"
        )
