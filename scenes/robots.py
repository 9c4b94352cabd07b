"""The Stretch models a scene can name (`[robot] model = "RE2"`) and what each implies.

    model  robot      stretch_body's model_name   free wrist's yaw stops
    RE2    Stretch 2  RE2V0                        -85.5 to 256.5 deg (the study's robot)
    SE3    Stretch 3  SE3                          -80.7 to 261.3 deg

The stops come from Hello Robot's stretch_body 0.7.31 parameters: the wrist yaw joint
(`RE2V0_wrist_yaw` in robot_params_RE2V0.py, `SE3_wrist_yaw_DW3` in robot_params_SE3.py, and
the `wrist_yaw` entry of each file's configuration template) has `range_t = [0, 9340]` encoder
ticks, `gr = 2.4`, `flip_encoder_polarity = 1`, and a nominal calibrated zero `zero_t` of 7005
on the RE2 and 7136 on the SE3. stretch_body's hard limits (dynamixel_hello_XL430.py,
`ticks_to_world_rad(t) = polarity * (t - zero_t) * 2 pi / 4096 / gr`, the flipped polarity
putting the upper stop at range_t[0]) are then -(9340 - zero_t) and zero_t ticks times
360 / 4096 / 2.4 deg: -85.51 to 256.53 deg on the RE2, -80.71 to 261.33 deg on the SE3, 342 deg
apart on both. The table keeps them to 0.1 deg (as the scenes always had the RE2's); each
robot's own calibration moves them, and the robot driver refuses a scene whose stops differ
from the robot's by more than `stretch.wrist_stops_tolerance`.

The arm is the same on both: stretch_body's configuration templates give the lift 0 to 1.10 m
(`lift.range_m`) and the arm 0 to 0.52 m (`arm.range_m`), and Hello Robot's URDFs (stretch_urdf
0.1.2: RE2V0 and SE3, joint_mast through joint_wrist_yaw) put the wrist yaw axis at
x = -0.0214 m, y = -(0.145 m + the arm's extension) in the base frame, whatever the lift height.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

from scenes.model import STRETCH_WRIST_YAW_LIMITS, Vec2

__all__ = ["MODELS", "StretchModel", "model_of_params", "model_with_stops", "wrist_yaw_stops"]

WRIST_RANGE_T = (0, 9340)  # encoder ticks, both models
WRIST_GEAR_RATIO = 2.4  # both models


def wrist_yaw_stops(
    zero_t: float,
    range_t: tuple[float, float] = WRIST_RANGE_T,
    gear_ratio: float = WRIST_GEAR_RATIO,
) -> Vec2:
    """stretch_body's hard limits (rad) of a flipped-polarity wrist yaw joint calibrated at
    `zero_t` ticks (4096 ticks a turn of the servo, `gear_ratio` turns of it a turn of the
    wrist): (min, max)."""
    rad_per_tick = 2.0 * math.pi / 4096.0 / gear_ratio
    return (-(range_t[1] - zero_t) * rad_per_tick, (zero_t - range_t[0]) * rad_per_tick)


@dataclass(frozen=True, slots=True)
class StretchModel:
    """One Stretch model.

    Attributes:
        name: what a scene writes (`robot.model`), e.g. "RE2".
        title: e.g. "Stretch 2".
        params: stretch_body's name of it (`robot.model_name` in the robot's parameters).
        wrist_zero_t: the wrist yaw's nominal calibrated zero, encoder ticks.
        wrist_yaw_limits: the free wrist's yaw stops, (min, max) rad (0: along the arm).
        wrist_axis_xy: the wrist yaw axis in the base frame with the arm in, (x, y) m; the
            arm's extension moves it along -y.
        lift_range, arm_range: the lift's and the arm's travel, (min, max) m.
    """

    name: str
    title: str
    params: str
    wrist_zero_t: int
    wrist_yaw_limits: Vec2
    wrist_axis_xy: Vec2 = (-0.0214, -0.145)
    lift_range: Vec2 = (0.0, 1.10)
    arm_range: Vec2 = (0.0, 0.52)

    def wrist_xy(self, arm_extension: float) -> Vec2:
        """The wrist yaw axis in the base frame with the arm out `arm_extension` m, (x, y) m."""
        x, y = self.wrist_axis_xy
        return (x, y - arm_extension)


MODELS: dict[str, StretchModel] = {
    "RE2": StretchModel("RE2", "Stretch 2", "RE2V0", 7005, STRETCH_WRIST_YAW_LIMITS),
    "SE3": StretchModel(
        "SE3", "Stretch 3", "SE3", 7136, (math.radians(-80.7), math.radians(261.3))
    ),
}


def model_of_params(model_name: str) -> StretchModel | None:
    """The model stretch_body calls `model_name` ("RE2V0", "SE3"), or None."""
    return next((m for m in MODELS.values() if m.params == model_name), None)


def model_with_stops(
    stops: Vec2, tolerance: float, models: Iterable[StretchModel] | None = None
) -> StretchModel | None:
    """The model (of `models`, default all) whose wrist yaw stops are nearest `stops` (rad),
    if within `tolerance` rad at both ends; else None."""

    def gap(m: StretchModel) -> float:
        return max(abs(a - b) for a, b in zip(m.wrist_yaw_limits, stops, strict=True))

    near = [(gap(m), m.name, m) for m in (MODELS.values() if models is None else models)]
    best = min(near, default=None)
    return best[2] if best is not None and best[0] <= tolerance else None
