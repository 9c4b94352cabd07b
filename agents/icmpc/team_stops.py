"""The wrist's yaw stops in the team rollouts (`agents.icmpc.team.TeamRollout`, step 4).

Planar points and unit vectors are complex numbers, as in the rollout: a stick direction in the
base frame is (sin yaw, -cos yaw), yaw in rad, 0 = along the arm. `gap_stop` finds the samples
whose free stick lies in the gap between stops that are less than a turn apart, `at_stop` holds
their stick at the stop and turns the base about its centre until the rigid stick points at the
person's end again, and `Turns` carries those turns along the rest of each sample's path.
`yaw_in_stops` is the yaw of stick directions within the stops.
"""

from __future__ import annotations

import math

import numpy as np

from agents.icmpc._common import FloatArray, IntArray

__all__ = ["Turns", "at_stop", "gap_stop", "yaw_in_stops"]


class Turns:
    """The turns of each sample's base path about the stops met so far, `(K,)` each: a point z
    of the path as planned goes to P + (z - Q) A (complex), a heading e to e A, an angle by
    `turn` rad. One turn about c by the unit complex s: P = Q = c, A = s."""

    def __init__(self, K: int) -> None:
        self.P = np.zeros(K, dtype=np.complex128)
        self.Q = np.zeros(K, dtype=np.complex128)
        self.A = np.ones(K, dtype=np.complex128)
        self.turn = np.zeros(K)
        self.first = np.ones(K, dtype=bool)  # no turn yet: P, Q free to be set

    def add(self, at: IntArray, c: np.ndarray, spin: np.ndarray, turn: FloatArray) -> None:
        """Turn samples `at` `(n,)` about their base centres c `(n,)` by spin `(n,)`."""
        first = self.first[at]
        P = self.P[at]
        self.P[at] = np.where(first, c, c + (P - c) * spin)
        self.Q[at] = np.where(first, c, self.Q[at])
        self.A[at] *= spin
        self.turn[at] += turn
        self.first[at] = False

    def shift(self, drag: np.ndarray) -> None:
        """Move every sample's path by drag `(K,)` m (complex)."""
        self.P += drag
        self.first[:] = False

    def apply(self, zb: np.ndarray, e: np.ndarray, th: FloatArray) -> None:
        """Turn one step's base centres, headings and angles `(K,)` as planned, in place."""
        zb -= self.Q
        zb *= self.A
        zb += self.P
        e *= self.A
        th += self.turn


def gap_stop(qf: np.ndarray, q: np.ndarray, lo: float, hi: float) -> FloatArray | None:
    """+1 / -1 where the free stick `qf` `(K,)` (base frame) lies in the gap between the stops
    (lo, hi) rad, entered from the upper / lower stop's side (the side the stick `q` `(K,)` was
    on), else 0; None when it lies in the gap nowhere."""
    mid = 0.5 * (hi + lo) + math.pi  # the gap's centre, rad
    centre = complex(math.sin(mid), -math.cos(mid))
    inside = (qf * np.conj(centre)).real > math.cos(0.5 * (2.0 * math.pi - hi + lo))
    if not inside.any():
        return None
    # CCW from the gap's centre lies the lower stop (lo + 2 pi), clockwise the upper
    side = np.where((q * np.conj(centre)).imag > 0.0, -1.0, 1.0)
    out: FloatArray = np.where(inside, side, 0.0)
    return out


def yaw_in_stops(q: np.ndarray, lo: float, hi: float) -> FloatArray:
    """Wrist yaw (rad) in [lo, lo + 2 pi) of stick directions `q` (any shape, complex, base
    frame); the yaw itself when the stops (lo, hi) rad are < 2 pi apart."""
    y = np.arctan2(q.real, -q.imag)
    y = np.where(y < lo - 1e-9, y + 2.0 * math.pi, y)
    y = np.where(y > hi + 1e-9, y - 2.0 * math.pi, y)  # rounding at the lower stop
    out: FloatArray = np.clip(y, lo, hi)
    return out


def at_stop(
    stop: FloatArray,
    limits: tuple[float, float],
    rw: complex,
    length: float,
    base: tuple[np.ndarray, np.ndarray, FloatArray],
    stick: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    turns: Turns,
) -> None:
    """Samples whose free stick passes a stop this step (`stop` `(K,)`: +1 upper, -1 lower, 0
    free): the stick held at the stop of `limits` (lo, hi) rad, the base turned about its
    centre until the rigid stick, from the wrist `rw` (base frame, complex, m) and `length` m
    long, points at the person's end again. In place, `(K,)` each: the step's base centre,
    heading and heading in rad `base` = (zb, e, th); `stick` = (w, zh, du, qf): the wrist, the
    person's end (read only), the stick's unit vector in the map and in the base frame; and the
    turn added to `turns`, which turns the rest of the base's path with it."""
    zb, e, th = base
    w, zh, du, qf = stick
    at = np.flatnonzero(stop)
    lim = np.where(stop[at] > 0.0, limits[1], limits[0])
    q = np.sin(lim) - 1j * np.cos(lim)  # the stick at the stop, base frame
    c = zb[at]
    e_at = e[at]
    turn = np.angle((zh[at] - c) * np.conj(e_at * (rw + length * q)))
    spin = np.exp(1j * turn)
    e_at *= spin
    e[at] = e_at
    th[at] += turn
    w[at] = c + e_at * rw
    du[at] = e_at * q
    qf[at] = q
    turns.add(at, c, spin, turn)
