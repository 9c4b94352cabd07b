"""WorldConfig: the physical parameters of the simulated world, SI, a unit on every field.

`--set world.KEY=VALUE` overrides any field (through `agents.config.apply_overrides`); every
value is checked here, and a bad one raises a ValueError that names the field and what was
expected. `sandbox.world` re-exports it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

_ZERO_OK = frozenset(
    {
        "start_jitter_xy",
        "goal_wait",
        "start_jitter_theta",
        "stick_solver_mass",
        "stick_solver_moment",
        "friction",
        "wall_thickness",
        "mocap_noise_xy",
        "mocap_noise_theta",
        "mocap_noise_v",
        "odom_noise_v",
        "odom_noise_omega",
    }
)


@dataclass(frozen=True, slots=True)
class WorldConfig:
    """Physical parameters of the simulated world; every value is SI with its unit below."""

    physics_hz: float = 120.0  # Hz, fixed physics step rate; a multiple of tick_hz
    tick_hz: float = 60.0  # Hz, driver tick rate (observations, person commands)
    odom_hz: float = 25.0  # Hz, rate of the base odometry samples in the observation
    solver_iterations: int = 30  # solver passes per physics step (pymunk default 10)
    wheel_separation: float = 0.3153  # m, Stretch 2 drive-wheel separation
    max_wheel_speed: float = 0.3  # m/s, per-wheel speed clip
    wheel_accel: float = 0.12  # m/s^2, per-wheel acceleration ramp
    robot_mass: float = 24.5  # kg, Stretch 2
    robot_max_force: float = 100.0  # N, drive and lateral grip of the wheels (~0.4 m g)
    robot_max_torque: float = 40.0  # N m, yaw torque of the base (> 120 N x 0.3 m wrist offset)
    person_mass: float = 70.0  # kg
    person_max_speed: float = 1.2  # m/s, commands are clipped to this walking speed
    person_max_force: float = 120.0  # N, a firm pull on a carried object (> the robot's grip)
    person_response_time: float = 0.12  # s, time constant of the person's velocity tracking
    person_turn_rate: float = 4.0  # rad/s, how fast the heading turns to the walking direction
    grasp_max_force: float = 200.0  # N, most a grasp (wrist or hand) holds before it slips
    drop_stretch: float = 0.05  # m, a grasp stretched further has dropped the stick
    stick_radius: float = 0.015  # m, half the stick's thickness
    stick_solver_mass: float = 1.0  # kg, least mass the solver gives the stick (see module doc)
    stick_solver_moment: float = 0.5  # kg m^2, least moment of inertia the solver gives it
    friction: float = 0.6  # contact friction coefficient, every shape
    wall_thickness: float = 0.05  # m, thickness of workspace walls (inner face on the boundary)
    mocap_noise_xy: float = 0.0  # m, std of the noise on tracked positions (robot, person)
    mocap_noise_theta: float = 0.0  # rad, std of the noise on tracked headings
    mocap_noise_v: float = 0.0  # m/s, std of the noise on the person's tracked velocity
    odom_noise_v: float = 0.0  # m/s, std of the noise on the odometry's forward speed
    odom_noise_omega: float = 0.0  # rad/s, std of the noise on the odometry's yaw rate
    start_jitter_xy: float = 0.0  # m, std of a random shift of the start (world generator)
    start_jitter_theta: float = 0.0  # rad, std of a random turn of the robot at the start
    rest_speed: float = 0.01  # m/s, base speed below which the robot counts as stopped
    rest_omega: float = 0.02  # rad/s, base yaw rate below which the robot counts as stopped
    # s, most a trial waits for the robot's stop after the goal region; 0: the trial ends when
    # the stick first reaches it (the rule of recordings made before the stop ended trials)
    goal_wait: float = 10.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            items = value if isinstance(value, tuple) else (value,)
            for x in items:
                if isinstance(x, bool) or not isinstance(x, int | float) or not math.isfinite(x):
                    raise ValueError(f"{f.name}: expected a finite number, got {value!r}")
                if f.name in _ZERO_OK:
                    if x < 0:
                        raise ValueError(f"{f.name}: expected a value >= 0, got {value!r}")
                elif x <= 0:
                    raise ValueError(f"{f.name}: expected a positive value, got {value!r}")
        ratio = self.physics_hz / self.tick_hz
        if abs(ratio - round(ratio)) > 1e-9:
            raise ValueError(
                f"physics_hz: expected a whole multiple of tick_hz ({self.tick_hz:g} Hz), "
                f"got {self.physics_hz:g} Hz"
            )
        if not isinstance(self.solver_iterations, int):
            raise ValueError(
                f"solver_iterations: expected an integer, got {self.solver_iterations!r}"
            )

    @property
    def substeps(self) -> int:
        """Physics steps per tick."""
        return int(round(self.physics_hz / self.tick_hz))
