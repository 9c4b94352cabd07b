"""SE(2) poses and the stick's geometry, vectorised over leading axes.

A pose is an array `(..., 3)` of `(x m, y m, theta rad)`. Names read as chains of frames:
`tf_map_obj = compose(compose(tf_map_robot, tf_robot_wrist), tf_wrist_obj)` is the pose of the
object in the map. The stick leaves the wrist along the wrist frame's -y axis, so at
`wrist_yaw = 0` it points along the arm (which points along the base's -y axis, the robot's
right). Sim and robot both derive the stick from the wrist through `stick_pose`.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

TWO_PI = 2.0 * math.pi


def wrap_angle(a: ArrayLike) -> FloatArray:
    """Wrap angles (rad, any shape) into [-pi, pi)."""
    return (np.asarray(a, dtype=float) + math.pi) % TWO_PI - math.pi


def wrap_scalar(a: float) -> float:
    """Wrap one angle (rad) into [-pi, pi) without numpy overhead."""
    return (a + math.pi) % TWO_PI - math.pi


def segment_distance(ax: float, ay: float, bx: float, by: float, px: float, py: float) -> float:
    """Distance (m) from the point p to the segment a-b, plain floats (one call per tick)."""
    dx, dy = bx - ax, by - ay
    den = dx * dx + dy * dy
    t = ((px - ax) * dx + (py - ay) * dy) / den if den > 0.0 else 0.0
    t = 0.0 if t < 0.0 else 1.0 if t > 1.0 else t  # clipped to the segment
    return math.hypot(ax + t * dx - px, ay + t * dy - py)


def rotate(v: ArrayLike, angle: ArrayLike) -> FloatArray:
    """Rotate planar vectors `(..., 2)` counter-clockwise by `angle` (rad, broadcastable)."""
    v = np.asarray(v, dtype=float)
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([c * v[..., 0] - s * v[..., 1], s * v[..., 0] + c * v[..., 1]], axis=-1)


def compose(tf_a_b: ArrayLike, tf_b_c: ArrayLike) -> FloatArray:
    """Pose of c in frame a, from b in a and c in b; `(..., 3)` each, broadcast."""
    ab = np.asarray(tf_a_b, dtype=float)
    bc = np.asarray(tf_b_c, dtype=float)
    c, s = np.cos(ab[..., 2]), np.sin(ab[..., 2])
    x = ab[..., 0] + c * bc[..., 0] - s * bc[..., 1]
    y = ab[..., 1] + s * bc[..., 0] + c * bc[..., 1]
    return np.stack([x, y, wrap_angle(ab[..., 2] + bc[..., 2])], axis=-1)


def inverse(tf_a_b: ArrayLike) -> FloatArray:
    """Pose of a in frame b, from b in a; `(..., 3)`."""
    ab = np.asarray(tf_a_b, dtype=float)
    c, s = np.cos(ab[..., 2]), np.sin(ab[..., 2])
    x = -(c * ab[..., 0] + s * ab[..., 1])
    y = -(-s * ab[..., 0] + c * ab[..., 1])
    return np.stack([x, y, wrap_angle(-ab[..., 2])], axis=-1)


def transform_points(tf_a_b: ArrayLike, points_b: ArrayLike) -> FloatArray:
    """Points `(..., 2)` given in frame b, expressed in frame a (pose `(..., 3)`)."""
    ab = np.asarray(tf_a_b, dtype=float)
    return ab[..., :2] + rotate(points_b, ab[..., 2])


def tf_robot_obj(
    wrist_xy_robot: ArrayLike, wrist_yaw: ArrayLike, stick_length: float
) -> FloatArray:
    """Stick-centre pose in the robot base frame from the wrist position and yaw.

    Args:
        wrist_xy_robot: wrist position in the base frame, `(..., 2)`, m.
        wrist_yaw: wrist yaw, rad, `(...)`.
        stick_length: m.
    Returns:
        `(..., 3)`: `(wrist_x, wrist_y, wrist_yaw)` composed with `(0, -L/2, 0)`.
    """
    w = np.asarray(wrist_xy_robot, dtype=float)
    yaw = np.asarray(wrist_yaw, dtype=float)
    tf_robot_wrist = np.concatenate([w, yaw[..., None] + np.zeros(w.shape[:-1] + (1,))], axis=-1)
    return compose(tf_robot_wrist, np.array([0.0, -0.5 * stick_length, 0.0]))


def stick_pose(
    tf_map_robot: ArrayLike, wrist_xy_robot: ArrayLike, wrist_yaw: ArrayLike, stick_length: float
) -> FloatArray:
    """Stick-centre pose in the map, `(..., 3)`: tf_map_robot ∘ tf_robot_wrist ∘ tf_wrist_obj."""
    return compose(tf_map_robot, tf_robot_obj(wrist_xy_robot, wrist_yaw, stick_length))


def stick_ends(tf_map_obj: ArrayLike, stick_length: float) -> tuple[FloatArray, FloatArray]:
    """Map positions `(..., 2)` of the wrist end and of the hand end of the stick."""
    half = 0.5 * stick_length
    wrist_end = transform_points(tf_map_obj, np.array([0.0, half]))
    hand_end = transform_points(tf_map_obj, np.array([0.0, -half]))
    return wrist_end, hand_end


def stick_pose_scalar(
    tf_map_robot: tuple[float, float, float],
    wrist_xy_robot: tuple[float, float],
    wrist_yaw: float,
    stick_length: float,
) -> tuple[float, float, float]:
    """`stick_pose` for one pose with plain floats (fast path for a single tick)."""
    x, y, th = tf_map_robot
    c, s = math.cos(th), math.sin(th)
    wx = x + c * wrist_xy_robot[0] - s * wrist_xy_robot[1]
    wy = y + s * wrist_xy_robot[0] + c * wrist_xy_robot[1]
    phi = th + wrist_yaw
    half = 0.5 * stick_length
    return (wx + half * math.sin(phi), wy - half * math.cos(phi), wrap_scalar(phi))
