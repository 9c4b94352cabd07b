"""`committed:left|right|random`: a simulated person who has decided how to pass the obstacles.

LEFT passes every obstacle on its +90° side seen from the goal (for the lab, walking -y: the
+x side); RIGHT on the other side (method.md §1). `random` draws the side from the person's
generator at reset. The person picks a side and keeps it, whatever the robot does.

Where they walk. Round each obstacle they have not yet left `beyond` behind (furthest from the
goal first) they keep out of a clearance circle of radius extent + `clearance` (their body, the
scene's `person_radius`, plus about 0.25 m of room): from wherever they are they take the
shortest way round it on their side, as one walks round a pillar (to the tangent point, along
the circle, then on parallel to the obstacle-goal axis until `beyond` past it, so the stick
trailing behind them clears it too), then to the goal. The route is recomputed from the tracked
pose every tick, so a person pushed off it by the stick goes back round on their side instead of
cutting a corner; `waypoints` is the route as planned from the start.

Who leads (`agents.humans.leading`). Side by side with the robot (the stick across the
obstacle-goal axis) and behind an obstacle, they walk ahead round it only if the swing round the
wrist that takes them ahead keeps their body `personal_space` + 5 cm clear of it with the robot
driving on meanwhile (at `ROBOT_PACE`); otherwise they let the robot lead past it: they drop
back round the wrist and follow with the stick trailing, for as long as the robot's end is on
their side of the obstacle and heads their way, until they are within `TRAIL_UNTIL` of it (0.7 m
short of it), where they take their own line round it.

How they carry. Along the stick they keep the pace of the robot's end (up to `lead_speed`
faster, leaning on it); across it they walk freely, swinging the stick round the free wrist.
When the robot carries the stick toward the other side of an obstacle not yet passed they pull:
along the stick, away from the wrist, they walk up to `pull_speed` faster than the robot's end.
Their drive is force-limited (the world turns a velocity error into at most m|dv|/tau of force,
capped by `WorldConfig.person_max_force`), so a gentle pull is felt through the stick and shows
in their velocity where the stick lets it (across it, swinging), which the robot's inference
reads; it does not drag the robot.

Who leads the stick over. While the robot's end is behind an obstacle not yet passed and not yet
clear of it on their side, and the stick runs across the obstacle-goal axis (more across than
along it: the two abreast), the person does not walk on toward the goal, which would carry the
stick into the obstacle: they step across toward their side and pull the robot's end over,
firmly (`insist_speed`, the whole of `person_max_force`, which beats the grip of the robot's
wheels), so the robot is dragged their way and their velocity shows where they are going. Side
by side with the robot on the other side, this is how a person who has made up their mind
takes the team their way; with a finite `give_way` (the study population's people) a robot
that keeps on past the obstacle on the other side is followed after that long instead
(`agents.humans.foresight`). In single file (the stick along the axis) the end behind follows
the one ahead round the obstacle, so they walk on. At a wrist yaw stop the stick is rigid with
the base and a step across it would shove the robot round: there they keep the robot's pace
across the stick too (up to `lead_speed`), as a person feels the stick go stiff. While the stick
or their body comes within `stick_clearance` of an obstacle they bend their path toward their
side; within `personal_space` of its outline they take no step toward it, even if that means
pushing back on the stick, and within `margin` of the workspace edge no step further out. The
walking velocity changes by at most `max_accel`. They see only the Observation (the stick comes
from the wrist through `agents.geometry`) and the Scene.

What they see coming (`agents.humans.foresight`). Whatever their plan, they keep the stick and
their body `stick_margin` off every obstacle over the next `look_ahead` s (slowing, stopping,
going with the robot's end or swinging theirs round the wrist); a person of `random` side
leans to the side their end starts on (`side_lean`); and a robot that keeps on past the
obstacle on the other side for `give_way` s is followed: they take its side (never, by
default). When the robot has stood still for `STALL_TIME` they stop following it and walk
their own way, nudging the stick (`pull_speed`) where they would otherwise wait on it. Their
helmet, which motion capture tracks, moves over their body as a walking head does (`head`,
`agents.humans.gait`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from agents.config import apply_overrides
from agents.geometry import stick_pose_scalar
from agents.humans.carrying import keep_clear, limit_accel, pace, robot_end_base
from agents.humans.foresight import GiveWay, guard_stick, p_left, side_lean
from agents.humans.gait import HeadMotion, head_from
from agents.humans.leading import follow_way, lead_across, pull_speed, steer
from agents.humans.passing import Pass, obstacle_extent, round_point, unit
from agents.humans.walking import CommittedConfig
from agents.registry import UnknownNameError
from agents.types import HumanCommand, Observation

if TYPE_CHECKING:
    from scenes.model import Scene

__all__ = ["SIDES", "CommittedConfig", "CommittedHuman", "make_committed"]

SIDES = ("left", "right", "random")
ARC_STEP = math.radians(30.0)  # rad between the arc points of the planned route
STALL_TIME = 2.0  # s the robot's base stands still before a person takes the lead (see read)
STILL_MOVE = 0.05  # m (or rad of heading): the base has moved once it is this far from where it was


class CommittedHuman:
    """A person committed to passing on one side; see the module docstring.

    Args:
        side: "left", "right" or "random".
        config: walking parameters.
        lead_over: whether they drag the robot's end over to their side (see "Who leads the
            stick over" in the module docstring); False walks on regardless.
        head: where motion capture sees their helmet (default: `HeadMotion()`).
        yielding: whether they give their side up for a robot that will not give way
            (`agents.humans.foresight.GiveWay`, after `config.give_way` s); a person who
            walks this one's way on a side chosen elsewhere (`SideWalker`) passes False.
    """

    def __init__(
        self,
        side: str = "left",
        config: CommittedConfig | None = None,
        lead_over: bool = True,
        head: HeadMotion | None = None,
        yielding: bool = True,
    ) -> None:
        if side not in SIDES:
            raise UnknownNameError(
                f"unknown side {side!r} for committed; expected one of: {', '.join(SIDES)}"
            )
        self.side = side
        self.name = f"committed:{side}"
        self.config = config or CommittedConfig()
        self.lead_over = lead_over
        self.head = head if head is not None else HeadMotion()
        self.yielding = GiveWay(self.config.give_way) if yielding else None
        self.chosen = side if side != "random" else "left"
        self.waypoints: list[tuple[float, float, float, float]] = []  # x, y, dir x, dir y
        self._passes: list[Pass] = []  # furthest from the goal first
        self._trail: set[int] = set()  # indices of the obstacles they let the robot lead past
        self._scene: Scene | None = None
        self._body_radius = 0.0  # m, the scene's person_radius (set at reset)
        self._cmd = (0.0, 0.0)
        self._t = 0.0
        self._moved_at = 0.0  # s, when the robot's base last moved
        self._anchor = (0.0, 0.0, 0.0)  # the base's pose then

    def reset(self, scene: Scene, start: str, rng: np.random.Generator) -> None:
        """Choose the side (`random`: from `rng`) and plan the route from the start."""
        self._scene, self._body_radius = scene, scene.person_radius
        if self.side == "random":
            left = p_left(side_lean(scene, start, self.config.side_lean))
            self.chosen = "left" if rng.random() < left else "right"
        self._cmd, self._t, self._moved_at = (0.0, 0.0), 0.0, 0.0
        self._anchor = scene.start(start).tf_map_robot
        if self.yielding is not None:
            self.yielding.reset()
        self._take(self.chosen)
        st = scene.start(start)
        x, y, phi = stick_pose_scalar(
            st.tf_map_robot, scene.wrist_xy, st.wrist_yaw, scene.stick_length
        )
        half = 0.5 * scene.stick_length
        self.waypoints = self._plan(x + half * math.sin(phi), y - half * math.cos(phi))

    def _take(self, side: str) -> None:
        """Pass every obstacle on `side` from now on (the obstacles as seen from it)."""
        scene = self._scene
        assert scene is not None
        self.chosen, self._trail = side, set()
        s = 1.0 if side == "left" else -1.0
        (gx, gy), passes = scene.goal, []
        for ob in scene.obstacles:
            ox, oy = ob.centre
            dx, dy = unit(gx - ox, gy - oy)
            extent = obstacle_extent(ob)
            p = Pass(
                ox,
                oy,
                extent,
                extent + self.config.clearance,
                dx,
                dy,
                -s * dy,
                s * dx,
                s,
                ob.outline(),
            )
            passes.append((math.hypot(gx - ox, gy - oy), p))
        self._passes = [p for _, p in sorted(passes, key=lambda a: -a[0])]

    @property
    def passes(self) -> list[Pass]:
        """The obstacles as this person passes them, furthest from the goal first."""
        return self._passes

    def _plan(self, hx: float, hy: float) -> list[tuple[float, float, float, float]]:
        """The route from (hx, hy) as waypoints (x, y, unit direction of travel), m."""
        out: list[tuple[float, float, float, float]] = []
        x, y = hx, hy
        for _ in range(100):
            _, p = self._active(x, y)
            tx, ty = self._route(p, x, y)
            n = math.hypot(tx - x, ty - y)
            if n < 1e-6:
                break
            step = min(n, p.radius * ARC_STEP) if p is not None else n
            ux, uy = (tx - x) / n, (ty - y) / n
            x, y = x + ux * step, y + uy * step
            out.append((x, y, ux, uy))
        return out

    def _active(self, hx: float, hy: float) -> tuple[int, Pass | None]:
        """The first obstacle the person has not yet left `beyond` behind (its index in
        `passes` and itself), or (-1, None)."""
        beyond = self.config.beyond
        for k, p in enumerate(self._passes):
            if (hx - p.cx) * p.dx + (hy - p.cy) * p.dy < beyond:  # p.along(hx, hy), inline
                return k, p
        return -1, None

    def _route(self, p: Pass | None, hx: float, hy: float) -> tuple[float, float]:
        """The point (m) to head for: round `p` on the side, or the goal."""
        sc = self._scene
        assert sc is not None
        if p is not None:
            off = self.config.beyond
            ex, ey = p.cx + p.radius * p.nx + off * p.dx, p.cy + p.radius * p.ny + off * p.dy
            return round_point(p, hx, hy, ex, ey)
        return sc.goal

    def read(self, obs: Observation) -> HumanCommand:
        """The walking velocity along the route, as the stick lets them, m/s."""
        return HumanCommand(*self.velocity(obs))

    def velocity(self, obs: Observation) -> tuple[float, float]:
        """`read` as a plain (vx, vy), m/s: for a person who walks this one's way."""
        cfg, sc = self.config, self._scene
        assert sc is not None, "CommittedHuman.read() before reset()"
        hx, hy, _ = obs.tf_map_human
        if self.waypoints:
            self._drop_reached(hx, hy)
        wrist, base = robot_end_base(obs, sc.wrist_xy)  # this tick's robot, for every step
        if self.yielding is not None:
            side = self.yielding.side(obs.t, self.chosen, self._passes, base)
            if side != self.chosen:
                self._take(side)
                self.waypoints = self._plan(hx, hy)
        stalled = self._stalled(obs)
        key, p = self._active(hx, hy)
        wx, wy = wrist[0], wrist[1]
        stick = unit(hx - wx, hy - wy)  # along the stick, from the robot's end to the person
        way = follow_way(cfg, self._trail, obs, key, p, wrist, stick, hx, hy, self._body_radius)
        if way is None or (stalled and not (way[0] or way[1])):  # along the route
            tx, ty = self._route(p, hx, hy)
            way = unit(tx - hx, ty - hy)
        ux, uy = way
        if ux or uy:
            ux, uy = steer(cfg, self._passes, wrist, hx, hy, ux, uy, self._body_radius)
            leading = False
            if self.lead_over:
                ux, uy, leading = lead_across(cfg, p, wrist, stick, ux, uy)
            pull = pull_speed(cfg, p, wrist, leading)
            lead = max(cfg.lead_speed, cfg.pull_speed) if stalled else None
            vx, vy = pace(
                cfg, obs, sc, wrist, cfg.preferred_speed * ux, cfg.preferred_speed * uy, pull, lead
            )
        else:  # following: the robot's end's pace, the stick trailing straight
            _, _, vx, vy = wrist
        vx, vy, _ = guard_stick(cfg, self._passes, wrist, hx, hy, vx, vy, self._body_radius)
        dt = max(0.0, obs.t - self._t)
        self._t = obs.t
        cmd = limit_accel(self._cmd, (vx, vy), cfg.max_accel, dt)
        self._cmd = keep_clear(cfg, self._passes, sc, hx, hy, *cmd)
        return self._cmd

    def _drop_reached(self, hx: float, hy: float) -> None:
        """Drop the planned waypoints (for display) that the person at (hx, hy) has reached."""
        radius, waypoints = self.config.waypoint_radius, self.waypoints
        while waypoints:
            wx, wy, dx, dy = waypoints[0]
            if math.hypot(wx - hx, wy - hy) > radius and (hx - wx) * dx + (hy - wy) * dy < 0.0:
                break
            waypoints.pop(0)

    def _stalled(self, obs: Observation) -> bool:
        """Whether the robot's base has stood still (within `STILL_MOVE`) for `STALL_TIME`."""
        x, y, th = obs.tf_map_robot
        ax, ay, ath = self._anchor
        turned = abs((th - ath + math.pi) % (2.0 * math.pi) - math.pi)
        if math.hypot(x - ax, y - ay) > STILL_MOVE or turned > STILL_MOVE:
            self._anchor, self._moved_at = (x, y, th), obs.t
        return obs.t - self._moved_at >= STALL_TIME


def make_committed(
    variant: str | None, overrides: Mapping[str, Mapping[str, Any]]
) -> CommittedHuman:
    """Registry factory: `committed:left`, `committed:right` or `committed:random`."""
    if variant not in SIDES:
        name = "committed" if variant is None else f"committed:{variant}"
        raise UnknownNameError(
            f"unknown person {name!r}; expected one of: "
            + ", ".join(f"committed:{s}" for s in SIDES)
        )
    cfg = apply_overrides(CommittedConfig(), overrides.get("committed"), "committed")
    return CommittedHuman(variant, cfg, head=head_from(overrides))
