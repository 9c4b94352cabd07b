"""The physical world of one trial: a pymunk Space holding the Stretch, the stick and the person.

SI units, map frame, y up. One `World` is built per episode (pymunk keeps hidden contact state,
so a fresh Space each reset) and advanced one tick at a time with a fixed physics step; the
contact solver, its iteration count, slop and bias are set explicitly, so the same inputs give
a bit-identical run.

Bodies and joints (pymunk's top-down tank idea: a kinematic control body pulls a dynamic body
through joints with `max_bias = 0` and a capped `max_force`, so bodies have real contacts):
  * robot: a dynamic box (the base footprint). Each physics step the control body gets the
    twist of the ramped wheel speeds (`agents.diffdrive`); a PivotJoint (force cap
    `robot_max_force`, also the lateral grip: no slip below it) and a GearJoint (torque cap
    `robot_max_torque`) pull the base along.
  * stick: a dynamic segment pinned to the base at `scene.wrist_xy` (a free pivot, the wrist's
    yaw motor off) with a RotaryLimitJoint keeping `stick.angle - robot.angle` (the wrist yaw,
    0 = along the arm) within the Stretch's limits; the stick body's angle is theta_base + yaw,
    its local (0, +L/2) is the wrist end and (0, -L/2) the hand end, as `agents.geometry`.
  * person: a dynamic circle whose centre is the grasp point (the hand holds the stick end at
    the body centre, so the tracked pose of the person is the pose of the hand end). A control
    body moving at the commanded velocity pulls it through a PivotJoint whose force cap is set
    every physics step to m |v_cmd - v| / `person_response_time`, at most `person_max_force`:
    the person closes a velocity error like a damper instead of a stiff servo, so a small
    mismatch with the stick costs a small force, not the full cap. When the person walks
    against the stick the drive saturates and the person is dragged. The body does not rotate;
    its heading turns toward the walking direction at `person_turn_rate`.
  * grasps: PivotJoints wrist-stick and stick-hand capped at `grasp_max_force`. Their impulse / dt
    is the interaction force; their stretch is the distance between their two anchors.
  * mass ratio: the solver stick gets at least `stick_solver_mass` and `stick_solver_moment`.
    Sequential impulses move a 0.05 kg body between a 24.5 kg base and a 70 kg person by about
    m_stick/m_body of the error per iteration, so the pins and the wrist limit would open by
    centimetres; 1 kg and 0.5 kg m^2 hold them to a few mm, and the extra inertia costs under
    about 1 N at walking accelerations (about 1 m/s^2, 1 rad/s^2), against 120 N of drive.
  * static: obstacles (box, circle, polygon), scene walls and, when `workspace.walls`, four
    walls on the workspace boundary. The stick meets only static shapes; robot and person also
    meet each other.

Outcomes (collision, dropped, out_of_bounds, goal; their precedence), events and the
ground-truth readout are kept by the base class `sandbox.world_outcomes.WorldOutcomes`.
"""

from __future__ import annotations

import math

import numpy as np
import pymunk
import pymunk.autogeometry
from pymunk._chipmunk_cffi import lib as _cp

from agents.diffdrive import wheel_speeds
from agents.geometry import stick_pose_scalar
from agents.types import Event, Outcome
from sandbox.world_config import WorldConfig
from sandbox.world_outcomes import WorldOutcomes
from sandbox.world_read import BodyReader
from scenes.model import Obstacle, Scene

__all__ = ["World", "WorldConfig", "obstacle_shapes"]

# Chipmunk's functions the per-tick path calls, bound once
_get_velocity, _get_angle = _cp.cpBodyGetVelocity, _cp.cpBodyGetAngle
_set_velocity, _set_angular_velocity = _cp.cpBodySetVelocity, _cp.cpBodySetAngularVelocity
_set_max_force, _get_impulse = _cp.cpConstraintSetMaxForce, _cp.cpConstraintGetImpulse
_space_step = _cp.cpSpaceStep

ROBOT, PERSON, STICK, STATIC = 1, 2, 4, 8  # collision categories and collision types
_WHO = {STICK: "the stick", ROBOT: "the robot", PERSON: "the person"}


def _filter(category: int, mask: int) -> pymunk.ShapeFilter:
    return pymunk.ShapeFilter(categories=category, mask=mask)


def _is_convex(verts: tuple[tuple[float, float], ...]) -> bool:
    n = len(verts)
    signs = set()
    for i in range(n):
        (ax, ay), (bx, by), (cx, cy) = verts[i], verts[(i + 1) % n], verts[(i + 2) % n]
        cross = (bx - ax) * (cy - by) - (by - ay) * (cx - bx)
        if abs(cross) > 1e-12:
            signs.add(cross > 0)
    return len(signs) <= 1


def obstacle_shapes(body: pymunk.Body, ob: Obstacle) -> list[pymunk.Shape]:
    """Static collision shapes for one obstacle (a concave polygon becomes convex pieces)."""
    if ob.kind == "circle":
        return [pymunk.Circle(body, ob.radius, ob.centre)]
    verts = ob.outline()
    if _is_convex(verts):
        return [pymunk.Poly(body, verts)]
    pieces = pymunk.autogeometry.convex_decomposition(list(verts) + [verts[0]], 0.0)
    return [pymunk.Poly(body, piece) for piece in pieces]


class World(WorldOutcomes):
    """One trial's physics: build it from a scene and a start; call `step` once per tick.

    Args:
        scene: the task. start: the name of one of its start configurations.
        config: physical parameters (default `WorldConfig()`).
        rng: the world's generator; used only for the start jitter of the config.

    Attributes:
        t: time since the start, s (ticks / tick_hz). ticks: ticks taken.
        outcome: set once the world decides the trial is over (then it stays).
        space: the pymunk Space (for drawing); bodies `robot`, `stick`, `person`.
    """

    def __init__(
        self,
        scene: Scene,
        start: str,
        config: WorldConfig | None = None,
        rng: np.random.Generator | None = None,
    ) -> None:
        cfg = self.config = config or WorldConfig()
        self.scene = scene
        st = scene.start(start)
        self.dt = 1.0 / cfg.physics_hz
        self.substeps = cfg.substeps
        self.t, self.ticks, self._t_step = 0.0, 0, 0.0
        self.outcome: Outcome | None = None
        self._events: list[Event] = []
        self._contacts: list[tuple[float, str, str]] = []
        self._reached: tuple[float, float] | None = None
        self._static_names: dict[pymunk.Shape, str] = {}
        self.wheels = (0.0, 0.0)  # m/s, left and right wheel speeds after the ramp
        self._w_ctrl = 0.0  # rad/s, the yaw rate last given to the robot's control body
        x, y, th = st.tf_map_robot
        if rng is not None and (cfg.start_jitter_xy > 0 or cfg.start_jitter_theta > 0):
            jx, jy, jt = rng.standard_normal(3)
            x, y = x + cfg.start_jitter_xy * jx, y + cfg.start_jitter_xy * jy
            th += cfg.start_jitter_theta * jt
        self._build(scene, (x, y, th), st.wrist_yaw, st.human_heading)
        self._prepare_outcomes()
        self._read()
        self._at_limit = self._wrist_at_limit()

    # ----------------------------------------------------------------------------- building
    def _build(
        self, scene: Scene, pose: tuple[float, float, float], yaw: float, heading: float | None
    ) -> None:
        cfg = self.config
        space = self.space = pymunk.Space(threaded=False)
        space.solver_mode = pymunk.SolverMode.BASELINE
        space.iterations = cfg.solver_iterations
        space.gravity = (0.0, 0.0)
        space.damping = 1.0
        space.collision_slop = 0.001  # m of overlap left alone (pymunk's 0.1 is for pixels)
        space.collision_bias = (1.0 - 0.1) ** 60  # fraction of overlap left after 1 s
        space.collision_persistence = 3
        self.stick_length, self.wrist_xy = scene.stick_length, scene.wrist_xy
        base = self._build_robot(scene, pose)
        rod = self._build_stick(scene, pose, yaw)
        disc = self._build_person(scene, heading)
        for shape, cat, mask in (
            (base, ROBOT, STATIC | PERSON),
            (rod, STICK, STATIC),
            (disc, PERSON, STATIC | ROBOT),
        ):
            shape.filter, shape.collision_type = _filter(cat, mask), cat
            shape.friction = cfg.friction
            space.add(shape)
        self._add_static(scene)
        for kind in (STICK, ROBOT, PERSON):
            space.on_collision(kind, STATIC, begin=self._on_static, data=_WHO[kind])
        space.on_collision(ROBOT, PERSON, begin=self._on_robot_person)
        # the per-tick path calls Chipmunk through pymunk's cffi handles (pymunk 7): each
        # property of the public API costs about a microsecond of Python
        self._c_space = space._space
        self._c_robot, self._c_robot_ctrl = self.robot._body, self._robot_ctrl._body
        self._c_stick, self._c_person = self.stick._body, self.person._body
        self._c_person_ctrl = self._person_ctrl._body
        joints = (self.wrist, self.hand, self._robot_drive, self._person_drive)
        self._c_joints = tuple(j._constraint for j in joints)
        self._bodies = BodyReader(  # the state `_read` caches, in one call
            space,
            (
                (self.robot, ("angle", "x", "y", "vx", "vy", "omega")),
                (self.stick, ("angle", "x", "y")),
                (self.person, ("x", "y", "vx", "vy")),
            ),
        )
        # constants of the per-tick path, computed as the step computed them
        self._wheel_step = cfg.wheel_accel * self.dt  # m/s a wheel's speed changes per step
        self._person_gain = cfg.person_mass / cfg.person_response_time  # N per m/s of error
        self._half_length, self._inv_dt = 0.5 * self.stick_length, 1.0 / self.dt
        self._step_constants = (
            cfg.person_max_speed,
            cfg.wheel_separation,
            cfg.max_wheel_speed,
            self._wheel_step,
            self._person_gain,
            cfg.person_max_force,
            self.dt,
            self.substeps,
        )
        self._step_handles = (
            self._c_robot,
            self._c_robot_ctrl,
            self._c_person,
            self._c_person_ctrl,
            self._c_joints[3],
            self._c_space,
        )

    def _build_robot(self, scene: Scene, pose: tuple[float, float, float]) -> pymunk.Shape:
        """The base, its control body and its velocity drive; returns the footprint shape."""
        cfg, (x, y, th) = self.config, pose
        mass = cfg.robot_mass
        robot = self.robot = pymunk.Body(mass, pymunk.moment_for_box(mass, scene.base_size))
        robot.position, robot.angle = (x, y), th
        ctrl = self._robot_ctrl = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        ctrl.position, ctrl.angle = (x, y), th
        drive = self._robot_drive = pymunk.PivotJoint(ctrl, robot, (0.0, 0.0), (0.0, 0.0))
        drive.max_bias, drive.max_force = 0.0, cfg.robot_max_force
        gear = pymunk.GearJoint(ctrl, robot, 0.0, 1.0)
        gear.max_bias, gear.max_force = 0.0, cfg.robot_max_torque
        self.space.add(robot, ctrl, drive, gear)
        return pymunk.Poly.create_box(robot, scene.base_size)

    def _build_stick(
        self, scene: Scene, pose: tuple[float, float, float], yaw: float
    ) -> pymunk.Shape:
        """The stick on the free wrist, within the yaw limits; returns its segment shape."""
        cfg, L = self.config, scene.stick_length
        sx, sy, _ = stick_pose_scalar(pose, scene.wrist_xy, yaw, L)
        m_s = max(scene.stick_mass, cfg.stick_solver_mass)
        stick = self.stick = pymunk.Body(m_s, max(m_s * L * L / 12.0, cfg.stick_solver_moment))
        stick.position, stick.angle = (sx, sy), pose[2] + yaw  # unwrapped: the limit reads it
        wrist = self.wrist = pymunk.PivotJoint(self.robot, stick, scene.wrist_xy, (0.0, 0.5 * L))
        wrist.max_force = cfg.grasp_max_force
        limit = pymunk.RotaryLimitJoint(self.robot, stick, *scene.wrist_yaw_limits)
        self.space.add(stick, wrist, limit)
        return pymunk.Segment(stick, (0.0, 0.5 * L), (0.0, -0.5 * L), cfg.stick_radius)

    def _build_person(self, scene: Scene, heading: float | None) -> pymunk.Shape:
        """The person at the stick's far end (grasp at the body centre); returns the disc."""
        cfg, L = self.config, scene.stick_length
        (sx, sy), phi = self.stick.position, self.stick.angle
        hx, hy = sx + 0.5 * L * math.sin(phi), sy - 0.5 * L * math.cos(phi)
        gx, gy = scene.goal
        self.heading = heading if heading is not None else math.atan2(gy - hy, gx - hx)
        person = self.person = pymunk.Body(cfg.person_mass, math.inf)  # it does not spin
        person.position = (hx, hy)
        ctrl = self._person_ctrl = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        ctrl.position = (hx, hy)
        drive = self._person_drive = pymunk.PivotJoint(ctrl, person, (0.0, 0.0), (0.0, 0.0))
        drive.max_bias, drive.max_force = 0.0, cfg.person_max_force
        hand = self.hand = pymunk.PivotJoint(self.stick, person, (0.0, -0.5 * L), (0.0, 0.0))
        hand.max_force = cfg.grasp_max_force
        self.space.add(person, ctrl, drive, hand)
        return pymunk.Circle(person, scene.person_radius)

    def _add_static(self, scene: Scene) -> None:
        body = self.space.static_body
        named: list[tuple[pymunk.Shape, str]] = []
        for i, ob in enumerate(scene.obstacles):
            cx, cy = ob.centre
            for shape in obstacle_shapes(body, ob):
                named.append((shape, f"obstacles[{i}] ({ob.kind} at ({cx:.2f}, {cy:.2f}))"))
        for i, w in enumerate(scene.walls):
            named.append((pymunk.Segment(body, w.a, w.b, 0.5 * w.thickness), f"walls[{i}]"))
        ws = scene.workspace
        if ws.walls:
            r = 0.5 * self.config.wall_thickness
            x0, x1, y0, y1 = ws.x_min - r, ws.x_max + r, ws.y_min - r, ws.y_max + r
            for name, a, b in (
                (f"the workspace wall at x = {ws.x_min:g}", (x0, y0), (x0, y1)),
                (f"the workspace wall at x = {ws.x_max:g}", (x1, y0), (x1, y1)),
                (f"the workspace wall at y = {ws.y_min:g}", (x0, y0), (x1, y0)),
                (f"the workspace wall at y = {ws.y_max:g}", (x0, y1), (x1, y1)),
            ):
                named.append((pymunk.Segment(body, a, b, r), name))
        for shape, name in named:
            shape.filter = _filter(STATIC, ROBOT | PERSON | STICK)
            shape.collision_type, shape.friction = STATIC, self.config.friction
            self._static_names[shape] = name
            self.space.add(shape)

    def _on_static(self, arbiter: pymunk.Arbiter, space: pymunk.Space, who: str) -> None:
        name = self._static_names.get(arbiter.shapes[1], "a static shape")
        self._contacts.append((self._t_step, who, name))

    def _on_robot_person(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        self._events.append(Event(self._t_step, "contact", "the robot touched the person"))

    # ----------------------------------------------------------------------------- stepping
    def step(self, v: float, omega: float, vx: float, vy: float) -> None:
        """Advance one tick: robot command `(v m/s, omega rad/s)`, person command `(vx, vy)` m/s.

        The person's command is clipped to `person_max_speed`; the robot's goes through the
        actuator model (per-wheel clip and ramp, `agents.diffdrive`) in every physics step.
        """
        max_speed, sep, max_wheel, dv, gain, f_max, dt, substeps = self._step_constants
        robot, ctrl, person, p_ctrl, p_drive, space = self._step_handles
        cos, sin, hypot, copysign = math.cos, math.sin, math.hypot, math.copysign
        speed = hypot(vx, vy)
        if speed > max_speed:
            vx, vy = vx * max_speed / speed, vy * max_speed / speed
        _set_velocity(p_ctrl, (vx, vy))
        target_l, target_r = wheel_speeds(v, omega, sep, max_wheel)
        left, right = self.wheels
        n0 = self.ticks * substeps
        w_ctrl = self._w_ctrl
        # nothing moves a body between ticks: the first step starts from what `_read` read
        (pvx, pvy), th = self.person_v, self.robot_th
        for k in range(substeps):
            if k:
                pv = _get_velocity(person)
                pvx, pvy, th = pv.x, pv.y, _get_angle(robot)
            f = gain * hypot(vx - pvx, vy - pvy)
            _set_max_force(p_drive, f if f < f_max else f_max)
            # agents.diffdrive.ramp of each wheel, inline (it runs every physics step)
            if target_l > left + dv:
                left = left + dv
            elif target_l < left - dv:
                left = left - dv
            else:
                left = target_l
            if target_r > right + dv:
                right = right + dv
            elif target_r < right - dv:
                right = right - dv
            else:
                right = target_r
            v_b, w_b = 0.5 * (left + right), (right - left) / sep
            _set_velocity(ctrl, (v_b * cos(th), v_b * sin(th)))
            # the control body keeps its yaw rate until set: set it when it changes (a zero's
            # sign too), as while a wheel ramps
            if w_b != w_ctrl or (w_b == 0.0 and copysign(1.0, w_b) != copysign(1.0, w_ctrl)):
                _set_angular_velocity(ctrl, w_b)
                w_ctrl = w_b
            self._t_step = (n0 + k + 1) * dt
            _space_step(space, dt)
        self.wheels, self._w_ctrl = (left, right), w_ctrl
        self.ticks += 1
        self.t = self.ticks / self.config.tick_hz
        self._read()
        self._turn_heading()
        self._close_tick()

    def _read(self) -> None:
        """Cache the state of this tick as plain floats."""
        th, x, y, vx, vy, w, phi, sx, sy, px, py, pvx, pvy = self._bodies.read()
        self.robot_xy, self.robot_th, self.robot_v, self.robot_omega = (x, y), th, (vx, vy), w
        self.stick_xy, self.stick_th = (sx, sy), phi
        self.person_xy, self.person_v = (px, py), (pvx, pvy)
        half = self._half_length
        ex, ey = -half * math.sin(phi), half * math.cos(phi)  # centre -> wrist end
        wex, wey, hex_, hey = sx + ex, sy + ey, sx - ex, sy - ey
        self.wrist_end, self.hand_end = (wex, wey), (hex_, hey)
        c, sn = math.cos(th), math.sin(th)
        wx, wy = self.wrist_xy
        ax, ay = x + c * wx - sn * wy, y + sn * wx + c * wy
        self.wrist_stretch = math.hypot(ax - wex, ay - wey)
        self.hand_stretch = math.hypot(px - hex_, py - hey)
        inv_dt, impulse = self._inv_dt, _get_impulse
        wrist, hand, r_drive, p_drive = self._c_joints
        self.wrist_force, self.hand_force = impulse(wrist) * inv_dt, impulse(hand) * inv_dt
        self.robot_drive_force = impulse(r_drive) * inv_dt
        self.person_drive_force = impulse(p_drive) * inv_dt

    def _turn_heading(self) -> None:
        vx, vy = self.person_v
        if vx * vx + vy * vy > 0.01:  # walking faster than 0.1 m/s
            err = (math.atan2(vy, vx) - self.heading + math.pi) % (2.0 * math.pi) - math.pi
            cap = self.config.person_turn_rate / self.config.tick_hz
            self.heading += cap if err > cap else -cap if err < -cap else err
            self.heading = (self.heading + math.pi) % (2.0 * math.pi) - math.pi
