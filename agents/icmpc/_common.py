"""Small array helpers shared by the inference models (numpy only, no public API).

Every helper is NaN-free for finite inputs: a zero vector normalises to the zero vector,
`0 log 0` is 0, and an all-zero weight row normalises to the uniform distribution.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

TAU = 2.0 * math.pi
RECIP_LN_2 = 1.0 / math.log(2.0)
N_DIRECTIONS = 8
NO_ACTION = 8
N_BINS = 9
MIN_SPEED = 0.1  # m/s; slower planar speeds are "no action"

# The 8 unit directions d_k = (cos k*tau/8, sin k*tau/8), k = 0..7, shape (8, 2).
DIRECTION_ANGLES = np.arange(float(N_DIRECTIONS)) / N_DIRECTIONS * TAU
DIRECTIONS = np.stack([np.cos(DIRECTION_ANGLES), np.sin(DIRECTION_ANGLES)], axis=1)


def rows(a: ArrayLike, width: int) -> FloatArray:
    """`a` as float rows `(N, width)`; a single `(width,)` vector becomes one row."""
    arr = np.asarray(a, dtype=np.float64)
    if arr.shape[-1:] != (width,):
        raise ValueError(f"expected shape (..., {width}), got {arr.shape}")
    return arr.reshape(-1, width)


def rot_matrix(alpha: float) -> FloatArray:
    """CCW rotation by `alpha` (rad) as a 2x2 matrix acting on column vectors."""
    c, s = math.cos(alpha), math.sin(alpha)
    return np.array([[c, -s], [s, c]])


def norm2(v: FloatArray) -> FloatArray:
    """Euclidean norm of `(..., 2)` vectors as `sqrt(x*x + y*y)`, shape `(...)`."""
    x, y = v[..., 0], v[..., 1]
    with np.errstate(over="ignore"):  # |v| beyond 1e154 overflows to inf: unit() gives 0
        n: FloatArray = np.sqrt(x * x + y * y)
    return n


def unit(v: FloatArray) -> FloatArray:
    """`v / |v|` for `(..., 2)` vectors; zero (and underflowing) vectors map to zero."""
    n = norm2(v)[..., None]
    out: FloatArray = v / np.where(n > 0.0, n, 1.0)
    return out


def signed_angle(a: FloatArray, b: FloatArray) -> FloatArray:
    """Signed CCW angle (rad, [-pi, pi]) from `a` to `b`, both `(..., 2)`; 0 if either is 0."""
    ua, ub = unit(a), unit(b)
    cross = ua[..., 0] * ub[..., 1] - ua[..., 1] * ub[..., 0]
    dot = ua[..., 0] * ub[..., 0] + ua[..., 1] * ub[..., 1]
    out: FloatArray = np.arctan2(cross, dot)
    return out


def direction_bin(angle: ArrayLike) -> IntArray:
    """Index (0..7) of the compass direction nearest to `angle` (rad), ties to even.

    The angle is mapped into [0, 2*pi) by adding 2*pi to negative values, then binned as
    `round(angle / (2*pi) * 8) mod 8` with round-half-to-even (Python's and numpy's `round`).
    """
    a = np.asarray(angle, dtype=np.float64)
    a = np.where(a < 0.0, a + TAU, a)
    out: IntArray = np.round(a / TAU * N_DIRECTIONS).astype(np.int64) % N_DIRECTIONS
    return out


def velocity_bin(v: ArrayLike) -> IntArray:
    """Action bin of planar velocities `(..., 2)` m/s: 8 below `MIN_SPEED`, else direction."""
    vv = np.asarray(v, dtype=np.float64)
    vx, vy = vv[..., 0], vv[..., 1]
    with np.errstate(over="ignore"):
        still = np.sqrt(vx * vx + vy * vy) < MIN_SPEED
    out: IntArray = np.where(still, NO_ACTION, direction_bin(np.arctan2(vy, vx)))
    return out


def entropy_bits(P: ArrayLike) -> FloatArray:
    """Shannon entropy in bits of each row of `P` `(N, n)`, with `0 log 0 = 0`; shape `(N,)`."""
    p = np.atleast_2d(np.asarray(P, dtype=np.float64))
    safe = np.where(p > 0.0, p, 1.0)
    h: FloatArray = (-(p * np.log(safe))).sum(axis=-1) * RECIP_LN_2
    return np.clip(h, 0.0, math.log2(p.shape[-1]))  # rounding can pass log2(n) by an ulp


def binary_entropy_bits(p: FloatArray) -> FloatArray:
    """Entropy in bits of a two-class distribution `(p, 1 - p)`, elementwise."""
    q = 1.0 - p
    h = -(p * np.log(np.where(p > 0.0, p, 1.0)) + q * np.log(np.where(q > 0.0, q, 1.0)))
    out: FloatArray = np.clip(h * RECIP_LN_2, 0.0, 1.0)  # rounding can pass 1 bit by an ulp
    return out


def normalise_rows(w: FloatArray) -> FloatArray:
    """Rows of non-negative weights `(N, n)` scaled to sum to 1 (uniform if a row is all 0)."""
    z = w.sum(axis=-1, keepdims=True)
    n = w.shape[-1]
    out: FloatArray = np.where(z > 0.0, w / np.where(z > 0.0, z, 1.0), 1.0 / n)
    return out


def mode(P: ArrayLike) -> IntArray:
    """Index of the most likely column of each row of `P` `(N, n)`; ties go to the lower index."""
    out: IntArray = np.argmax(np.atleast_2d(np.asarray(P, dtype=np.float64)), axis=-1)
    return out
