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
from scenes.model import Obstacle, Scene

__all__ = ["World", "WorldConfig", "obstacle_shapes"]

# Chipmunk's functions the per-tick path calls, bound once
_get_position, _get_velocity = _cp.cpBodyGetPosition, _cp.cpBodyGetVelocity
_get_angle, _get_angular_velocity = _cp.cpBodyGetAngle, _cp.cpBodyGetAngularVelocity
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
        x, y, th = st.tf_map_robot
        if rng is not None and (cfg.start_jitter_xy > 0 or cfg.start_jitter_theta > 0):
            jx, jy, jt = rng.standard_normal(3)
            x, y = x + cfg.start_jitter_xy * jx, y + cfg.start_jitter_xy * jy
            th += cfg.start_jitter_theta * jt
        self._build(scene, (x, y, th), st.wrist_yaw, st.human_heading)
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
        # constants of the per-tick path, computed as the step computed them
        self._wheel_step = cfg.wheel_accel * self.dt  # m/s a wheel's speed changes per step
        self._person_gain = cfg.person_mass / cfg.person_response_time  # N per m/s of error
        self._half_length, self._inv_dt = 0.5 * self.stick_length, 1.0 / self.dt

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
        cfg = self.config
        speed = math.hypot(vx, vy)
        if speed > cfg.person_max_speed:
            vx, vy = vx * cfg.person_max_speed / speed, vy * cfg.person_max_speed / speed
        _set_velocity(self._c_person_ctrl, (vx, vy))
        sep = cfg.wheel_separation
        target_l, target_r = wheel_speeds(v, omega, sep, cfg.max_wheel_speed)
        dv = self._wheel_step
        left, right = self.wheels
        robot, ctrl, space, dt = self._c_robot, self._c_robot_ctrl, self._c_space, self.dt
        person, p_drive = self._c_person, self._c_joints[3]
        gain, f_max = self._person_gain, cfg.person_max_force
        n0 = self.ticks * self.substeps
        cos, sin, hypot = math.cos, math.sin, math.hypot
        for k in range(self.substeps):
            pv = _get_velocity(person)
            f = gain * hypot(vx - pv.x, vy - pv.y)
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
            v_b = 0.5 * (left + right)
            th = _get_angle(robot)
            _set_velocity(ctrl, (v_b * cos(th), v_b * sin(th)))
            _set_angular_velocity(ctrl, (right - left) / sep)
            self._t_step = (n0 + k + 1) * dt
            _space_step(space, dt)
        self.wheels = (left, right)
        self.ticks += 1
        self.t = self.ticks / cfg.tick_hz
        self._read()
        self._turn_heading()
        self._close_tick()

    def _read(self) -> None:
        """Cache the state of this tick as plain floats."""
        r, s, p = self._c_robot, self._c_stick, self._c_person
        pos, vel = _get_position(r), _get_velocity(r)
        x, y, th = pos.x, pos.y, _get_angle(r)
        self.robot_xy, self.robot_th = (x, y), th
        self.robot_v, self.robot_omega = (vel.x, vel.y), _get_angular_velocity(r)
        pos = _get_position(s)
        sx, sy, phi = pos.x, pos.y, _get_angle(s)
        self.stick_xy, self.stick_th = (sx, sy), phi
        half = self._half_length
        ex, ey = -half * math.sin(phi), half * math.cos(phi)  # centre -> wrist end
        wex, wey, hex_, hey = sx + ex, sy + ey, sx - ex, sy - ey
        self.wrist_end, self.hand_end = (wex, wey), (hex_, hey)
        pos, vel = _get_position(p), _get_velocity(p)
        px, py = pos.x, pos.y
        self.person_xy, self.person_v = (px, py), (vel.x, vel.y)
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
