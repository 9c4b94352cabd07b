"""Rollouts of the whole team (the carry profile): base, free wrist with yaw stops, stick, person.

`TeamRollout(s0, V) -> states (K, T, n)` predicts, for K sampled command sequences V `(K, T, 2)`
of (v m/s, omega rad/s) at once, the state after each of T steps of `dt` s. Map frame, SI.
The model is quasi-static (no inertia, no forces; each step the team is where the constraints
put it) and it transmits what the Stretch's free wrist and its stops transmit:

1. Base: the commands reach the wheels as they do on the robot. The safety layer scales
   (v, omega) down, keeping the curvature, until both wheel speeds v -+ omega B/2 are within
   `wheel_speed_max`; each wheel then ramps toward its target at `wheel_accel` m/s^2 from its
   current speed (odometry's twist now), as `agents.diffdrive` and the world model the Stretch
   (B = 0.3153 m, 0.3 m/s, 0.12 m/s^2). The base moves along the exact arc of the step's mean
   wheel speeds (exact for a ramp that does not saturate within the step).
2. Person: their end of the stick moves with the person's predicted velocity v_h, h' = h +
   v_h dt: held over the horizon (the paper's constant-velocity prediction), one per step, or
   turning toward where they head (the carry profile's `agents.icmpc.intent.Intent`: the
   paper's most likely action of the side their own action makes likelier).
3. Free wrist: the stick pivots at the wrist (`scene.wrist_xy` in the base frame), so it lies
   on the line from the wrist to h', and the person keeps its length: h = w + L n(h' - w).
   Along the stick the base holds (the person follows, or is followed); across it the person
   swings the stick round the wrist, which the base does not feel.
4. Stops: the wrist yaw (the stick's angle relative to the base, unwrapped, 0 = along the arm)
   is held within `robot.wrist_yaw_limits`. When the free stick would pass a stop, the stick
   is at the stop and rigid with the base, and the person's pull across it turns the base
   about its centre until the stick points at h' again (the person's 120 N beat the base's
   40 N m yaw torque at a lever of about 1 m; the world's test of a pull across the stick at a
   stop), and the rest of the base's path turns with it. The base's own turn into a stop is
   undone the same way: the person holds their end (`agents.icmpc.team_stops`).
5. Grip (`slip_speed`, off unless set): a person who walks along the stick faster than the
   wrist by more than `slip_speed` pulls (or pushes) harder than the wheels grip (the world:
   100 N against 70 kg / 0.12 s of the person's legs, 0.17 m/s) and drags the base along the
   stick by the excess. The planner leaves it off: a plan that counts on being pulled to the
   goal waits for it (the world's drag is slower, the base also turning, and a person on the
   keyboard pulls in bursts); `tests/test_team_model.py` measures the model with it.

The model is tested against the pymunk world on recorded trials (`tests/test_team_model.py`,
the person's end moving at their commanded velocity): the stick centre's error is about 3 mm
(median) and 4 cm (95th percentile) after 1 s, 6 mm and 5 cm after 3 s.

State components (each a contiguous `(K, T)` block; indices are module constants): the base
X, Y, TH (unwrapped), COS, SIN; the stick centre PX, PY and the unit vector UX, UY from the
wrist end to the person's end (as `StickRollout`, so the stick centre is at the same index);
the person's end HX, HY; the wrist YAW (rad; NaN without `with_yaw`); the base's mean speed VB
(m/s) and turn rate WB (rad/s) over the step; the person's end's velocity HVX, HVY over the step
(m/s); STOP (+1 at the upper stop, -1 at the lower, 0 free) after the step. `start(...)` gives
the state now `(n,)` and sets the person's prediction for the rollouts that follow.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from agents.diffdrive import MAX_WHEEL_SPEED, WHEEL_ACCEL, WHEEL_SEPARATION
from agents.icmpc.intent import Intent
from agents.icmpc.mppi import FloatArray, Workspace
from agents.icmpc.team_stops import Turns, at_stop, gap_stop, yaw_in_stops

__all__ = ["N_STATE", "TeamRollout"]

X, Y, TH, COS, SIN, PX, PY, UX, UY, HX, HY, YAW, VB, WB, HVX, HVY, STOP = range(17)
N_STATE = 17


def _turn(a: FloatArray) -> tuple[np.ndarray, FloatArray]:
    """exp(i a) and sin(a) / a for half-turns a (rad): Taylor series for |a| < 0.5 (exact to
    1e-10; a wheel speed limit of 0.3 m/s keeps |a| below 0.24 at dt = 0.25 s), numpy's
    functions beyond."""
    if not np.abs(a).max(initial=0.0) < 0.5:
        return np.exp(1j * a), np.sinc(a * (1.0 / math.pi))
    a2 = a * a
    sinc = 1.0 - a2 * (1.0 / 6.0 - a2 * (1.0 / 120.0 - a2 * (1.0 / 5040.0 - a2 / 362880.0)))
    rot = np.empty(a.shape, dtype=np.complex128)
    rot.real = 1.0 - a2 * (0.5 - a2 * (1.0 / 24.0 - a2 * (1.0 / 720.0 - a2 / 40320.0)))
    rot.imag = a * sinc
    out: FloatArray = sinc
    return rot, out


class TeamRollout:
    """The quasi-static team model of the module docstring, vectorised over K samples.

    Args:
        dt: step, s.
        wrist_xy: the wrist's pivot in the base frame, m. stick_length: L, m.
        yaw_limits: the wrist's stops (lo, hi), rad, lo < 0 < hi.
        wheel_separation: B, m. wheel_speed_max: per wheel, m/s. wheel_accel: m/s^2.
        slip_speed: m/s, how much faster than the wrist along the stick the person can walk
            before their pull (or push) beats the wheels' grip and drags the base (0: never).
        with_yaw: fill the YAW component; False leaves it NaN where the stops are less than a
            turn apart (no cost needs it, and it costs an arctangent per state).
    """

    def __init__(
        self,
        dt: float,
        wrist_xy: ArrayLike,
        stick_length: float,
        yaw_limits: tuple[float, float],
        wheel_separation: float = WHEEL_SEPARATION,
        wheel_speed_max: float = MAX_WHEEL_SPEED,
        wheel_accel: float = WHEEL_ACCEL,
        slip_speed: float = 0.0,
        with_yaw: bool = True,
    ) -> None:
        if not dt > 0:
            raise ValueError(f"dt: expected a positive step in s, got {dt}")
        self.dt = float(dt)
        self.wrist = np.asarray(wrist_xy, dtype=np.float64).reshape(2)
        self.length = float(stick_length)
        self.lo, self.hi = float(yaw_limits[0]), float(yaw_limits[1])
        self.sep, self.wmax, self.accel = wheel_separation, wheel_speed_max, wheel_accel
        self.slip = float(slip_speed) if slip_speed > 0.0 else math.inf
        self.with_yaw = with_yaw
        self.v_human: FloatArray = np.zeros(2)
        self.intent: Intent | None = None
        self._ws = Workspace()

    def start(
        self,
        tf_map_robot: tuple[float, float, float],
        v_robot: tuple[float, float],
        wrist_yaw: float,
        v_map_human: ArrayLike,
        intent: Intent | None = None,
    ) -> FloatArray:
        """The state now `(N_STATE,)` from an observation, and the person's predicted velocity
        for the rollouts: `(2,)` m/s now, or `(T, 2)`, one per step; with an `intent`, the
        velocity now turns toward it (see `Intent`), else it is held over the horizon."""
        self.v_human = np.asarray(v_map_human, dtype=np.float64)
        self.intent = intent
        x, y, th = (float(a) for a in tf_map_robot)
        c, s = math.cos(th), math.sin(th)
        yaw = min(max(float(wrist_yaw), self.lo), self.hi)
        rx, ry = self.wrist
        wx, wy = x + c * rx - s * ry, y + s * rx + c * ry
        phi = th + yaw
        ux, uy = math.sin(phi), -math.cos(phi)
        half = 0.5 * self.length
        s0 = np.zeros(N_STATE)
        s0[[X, Y, TH, COS, SIN]] = x, y, th, c, s
        s0[[PX, PY, UX, UY]] = wx + half * ux, wy + half * uy, ux, uy
        s0[[HX, HY, YAW, VB, WB]] = wx + self.length * ux, wy + self.length * uy, yaw, *v_robot
        return s0

    def wheel_targets(self, V: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Left and right wheel targets `(K, T)` m/s: both scaled to the speed limit, keeping
        the curvature (the safety layer's bound)."""
        half = 0.5 * self.sep * V[..., 1]
        left, right = V[..., 0] - half, V[..., 0] + half
        top = np.maximum(np.abs(left), np.abs(right))
        f = np.where(top > self.wmax, self.wmax / np.maximum(top, 1e-12), 1.0)
        return left * f, right * f

    def __call__(self, s0: ArrayLike, V: FloatArray) -> FloatArray:
        """States after each step `(K, T, N_STATE)` from the state now `s0` `(N_STATE,)`.

        Planar points and unit vectors are complex numbers inside (one numpy call per
        product), held step-major `(T, K)` so that each step's samples are contiguous. The
        base's path is computed for the whole horizon at once; a sample whose stick meets a
        stop has the rest of its path turned about the base's centre then, which the loop
        applies to each later step as it reaches it (`Turns`). The result is a buffer reused
        by the next call with the same K and T.
        """
        s = np.asarray(s0, dtype=np.float64)
        K, T, _ = V.shape
        ws, dt, L = self._ws, self.dt, self.length
        v, a = self._base_twist(s, V)
        zb, e, th = self._base_path(s, v, a)  # (T, K) each: centre, heading, heading (rad)
        rw = complex(self.wrist[0], self.wrist[1])
        vh = np.broadcast_to(self.v_human, (T, 2)) if self.v_human.ndim == 1 else self.v_human
        dh = (vh[:, 0] + 1j * vh[:, 1]) * dt  # the person's proposed step, m
        yaw = np.full(K, s[YAW])
        q = np.full(K, complex(math.sin(s[YAW]), -math.cos(s[YAW])))  # stick, base frame
        zh = np.full(K, complex(s[HX], s[HY]))  # the person's end
        du_all = ws.get("cdu", (T, K), np.complex128)
        zh_all = ws.get("czh", (T, K), np.complex128)
        real = {k: ws.get(f"r{k}", (T, K)) for k in ("yaw", "stop")}
        gap = self.hi - self.lo < 2.0 * math.pi  # a direction names one yaw: no tracking
        slip = self.slip * dt
        turns: Turns | None = None  # the turns about the stops so far, None: none yet
        for t in range(T):
            if turns is not None:
                turns.apply(zb[t], e[t], th[t])
            w = e[t] * rw
            w += zb[t]  # the wrist after the step
            step = dh[t] if self.intent is None else self.intent.step(zh, dh[t], t, dt)
            zh_next = zh + step
            d = zh_next - w
            du = d * (1.0 / np.maximum(np.abs(d), 1e-9))  # numpy's complex / real, exactly
            qf = du * np.conj(e[t])  # the free stick in the base frame
            if gap:
                stop = gap_stop(qf, q, self.lo, self.hi)
            else:
                yaw = yaw + np.angle(qf * np.conj(q))
                stop = (yaw > self.hi).astype(np.float64) - (yaw < self.lo)
            if stop is not None and stop.any():
                turns = turns or Turns(K)
                limits = (self.lo, self.hi)
                at_stop(stop, limits, rw, L, (zb[t], e[t], th[t]), (w, zh_next, du, qf), turns)
                if not gap:
                    yaw = np.where(stop > 0.0, self.hi, np.where(stop < 0.0, self.lo, yaw))
            q = qf
            # along the stick the base holds unless the person pulls or pushes more than its
            # grip (their pace past the wrist's by over `slip`): then it slides with them
            if slip < math.inf:
                ahead = ((zh_next - w) * np.conj(du)).real - L  # their step past the length
                drag = (ahead - np.minimum(np.maximum(ahead, -slip), slip)) * du
                zb[t] += drag
                w += drag
                turns = turns or Turns(K)
                turns.shift(drag)
            zh = np.multiply(du, L, out=zh_all[t])
            zh += w
            du_all[t] = du
            if stop is None:
                real["stop"][t] = 0.0
            else:
                real["stop"][t] = stop
            if not gap:
                real["yaw"][t] = yaw
        if gap:
            real["yaw"][:] = self.yaw_of(du_all * np.conj(e)) if self.with_yaw else np.nan
        return self._unpack(
            s, {"zb": zb, "e": e, "du": du_all, "zh": zh_all}, {"th": th, **real}, v, a
        )

    def _base_path(
        self, s: FloatArray, v: FloatArray, a: FloatArray
    ) -> tuple[np.ndarray, np.ndarray, FloatArray]:
        """The base after each step, `(T, K)` each: centre (complex, m), heading (unit
        complex) and heading (rad, unwrapped), along the exact arcs of the mean twists."""
        rot, sinc = _turn(a)  # half a step's turn as a unit complex, sin(a) / a
        T, K = a.shape
        ws = self._ws
        e = ws.get("ce", (T, K), np.complex128)
        np.multiply(rot, rot, out=e)
        np.cumprod(e, axis=0, out=e)
        e *= complex(s[COS], s[SIN])
        mid = ws.get("cmid", (T, K), np.complex128)  # the heading half way through each step
        mid[0] = complex(s[COS], s[SIN])
        mid[1:] = e[:-1]
        mid *= rot
        zb = ws.get("czb", (T, K), np.complex128)
        np.multiply(mid, sinc * (v * self.dt), out=zb)  # the chord of each step's arc, m
        np.cumsum(zb, axis=0, out=zb)
        zb += complex(s[X], s[Y])
        th = ws.get("rth", (T, K))
        np.cumsum(a, axis=0, out=th)
        th *= 2.0
        th += s[TH]
        return zb, e, th

    def _base_twist(self, s: FloatArray, V: FloatArray) -> tuple[FloatArray, FloatArray]:
        """The base's mean speed (m/s) and half-turn (rad) over each step, `(T, K)` each: the
        wheels ramping from odometry's twist toward the bounded targets."""
        K, T, _ = V.shape
        tl, tr = self.wheel_targets(V)
        target = self._ws.get("wheel_target", (T, 2, K))
        target[:, 0], target[:, 1] = tl.T, tr.T
        wheels = np.empty((2, K))
        wheels[0], wheels[1] = s[VB] - 0.5 * self.sep * s[WB], s[VB] + 0.5 * self.sep * s[WB]
        mean = self._ws.get("wheel_mean", (T, 2, K))
        step = self.accel * self.dt
        for t in range(T):
            d = target[t] - wheels
            end = wheels + np.minimum(np.maximum(d, -step), step)
            frac = np.minimum(np.abs(d) * (1.0 / step), 1.0)  # share of the step spent ramping
            mean[t] = end - 0.5 * (end - wheels) * frac
            wheels = end
        v = 0.5 * (mean[:, 0] + mean[:, 1])
        a = (mean[:, 1] - mean[:, 0]) * (0.5 * self.dt / self.sep)
        return v, a

    def yaw_of(self, q: np.ndarray) -> FloatArray:
        """Wrist yaw (rad) in [lo, lo + 2 pi) of stick directions `q` in the base frame
        (complex, (sin yaw, -cos yaw)); the yaw itself when the stops are < 2 pi apart."""
        return yaw_in_stops(q, self.lo, self.hi)

    def _unpack(
        self,
        s: FloatArray,
        out: dict[str, np.ndarray],
        real: dict[str, FloatArray],
        v: FloatArray,
        a: FloatArray,
    ) -> FloatArray:
        """The states `(K, T, N_STATE)` from the loop's complex and real `(T, K)` records."""
        T, K = real["th"].shape
        buf = self._ws.get("states", (N_STATE, K, T))
        half = 0.5 * self.length
        zb, e, du, zh = out["zb"], out["e"], out["du"], out["zh"]
        buf[X], buf[Y], buf[COS], buf[SIN] = zb.real.T, zb.imag.T, e.real.T, e.imag.T
        buf[UX], buf[UY], buf[HX], buf[HY] = du.real.T, du.imag.T, zh.real.T, zh.imag.T
        buf[PX] = zh.real.T - half * du.real.T
        buf[PY] = zh.imag.T - half * du.imag.T
        buf[TH], buf[YAW], buf[STOP] = real["th"].T, real["yaw"].T, real["stop"].T
        buf[VB] = v.T
        buf[WB] = a.T * (2.0 / self.dt)
        buf[HVX, :, 0] = zh[0].real - s[HX]
        buf[HVY, :, 0] = zh[0].imag - s[HY]
        np.subtract(zh[1:].real.T, zh[:-1].real.T, out=buf[HVX, :, 1:])
        np.subtract(zh[1:].imag.T, zh[:-1].imag.T, out=buf[HVY, :, 1:])
        buf[HVX] *= 1.0 / self.dt
        buf[HVY] *= 1.0 / self.dt
        res: FloatArray = buf.transpose(1, 2, 0)
        return res
