"""The helmet marker of a walking person: where motion capture sees the head (`--set gait.KEY=V`).

The study tracked a marker on the person's helmet (method.md §6); its planar position is what the
robot differentiated for the person's velocity and what the acceleration metric reads. A head
does not glide with the hands on the stick: it moves in steps. The simulated person's body (the
disc the stick pulls on, whose centre is the hand end) moves as the person decides; `HeadMotion`
places the helmet over it as a head that walks:

* Steps and pauses. The head follows the hands one step at a time. A step starts when the hands
  will lead the head by half a `step_length` by the middle of the step (the lag now plus the
  hands' velocity times half a `step_time`); it takes `step_time` s and lands the head where the
  hands will be at its end, so the person then waits for the hands to draw ahead again. With the
  hands as slow as the Stretch (0.3 m/s at most) this is the study's observation that people
  "consistently alternate between taking a step and pausing to wait for the robot" (paper,
  Discussion). Between steps the feet stand but the trunk does not: it leans on after the
  hands on the stick, the head keeping `follow` of their velocity (the body sways over its
  standing feet as an inverted pendulum, the "ankle strategy"; how much of the hands' motion
  the head keeps in a pause is not measured anywhere we know of: `follow` is a modelling
  assumption, fitted by bench/calibrate.py). Once the hands cover more than half a
  `step_length` per `step_time` the steps chain without a pause, at first barely moving at
  each foot contact, and from a whole `step_length` per `step_time` on as continuous walking.
* Fore-aft. Within a step the head's velocity follows a smooth bell between its velocities at
  the step's ends: from and to standstill around a pause, and, when steps chain, dipping to
  (1 - `surge`) of the mean at each foot contact and rising to (1 + `surge`) between, the
  speed fluctuation of inverted-pendulum walking (the centre of mass's forward speed varies
  within every step as kinetic and potential energy are exchanged: Cavagna, Thys & Zamboni
  1976, J Physiol 262:639-657; about +-10-20 % at moderate speeds is our reading, not a
  tabulated figure: moderately sure).
* Lateral sway. Each step carries the head across from one side of the line of travel to the
  other by `sway` each side (one full side-to-side cycle every two steps, the stride), as the
  body's weight moves over each stance foot; it holds the side during a pause. Peak-to-peak
  mediolateral displacement of the centre of mass is about 7 cm at 0.7 m/s falling to about
  4 cm at 1.6 m/s (Orendurff et al. 2004, J Rehabil Res Dev 41(6A):829-834: fairly sure of
  these figures), so `sway` 0.02-0.035 m each side at the study's slow pace; the head follows
  the trunk laterally with little attenuation, which falls mostly on its vertical and fore-aft
  accelerations (Menz, Lord & Fitzpatrick 2003, Gait Posture 18(1):35-46: sure of the pattern,
  not of exact ratios).
* Step duration. One step from standstill to standstill, the weight shift before it included,
  takes about 0.6-1.0 s (gait initiation: Jian, Winter, Ishac & Gilchrist 1993, Gait Posture
  1:9-22; roughly sure); in continuous walking at 0.5-0.7 m/s the step time is about 0.7-0.9 s
  (cadence from the walk ratio, step length / steps per minute, about 0.0064 m min for young
  adults: Sekiya & Nagasaki 1998, Gait Posture 7:225-227; sure of the order). The population
  draws `step_time` and `step_length` per participant (agents/humans/traits.py, fitted by
  bench/calibrate.py within these ranges).

The vertical bob (2-5 cm) is left out: the analysis uses the marker's planar position. So is
the fixed offset of the head from the hands (they hold the stick in front of the body): neither
the robot nor the metrics read it. The head's motion is deterministic given the body's, so a
recording re-simulated with its person's commands reproduces the marker (`main.py check`).
Map frame, SI units, plain floats (one call per tick).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from agents.config import apply_overrides

__all__ = ["GaitConfig", "HeadMotion", "head_from"]


@dataclass(frozen=True, slots=True)
class GaitConfig:
    """How the helmet moves over the walking body (`--set gait.KEY=VALUE`).

    Attributes:
        enabled: False puts the helmet on the body's centre (no steps, no sway).
        step_time: duration of one step, s.
        step_length: a step starts when the hands will lead the head by half this by the step's
            middle; it is also the most the hands cover per `step_time` before the steps chain
            into continuous walking, m.
        sway: lateral excursion of the head each side of the line of travel, m.
        surge: fore-aft speed fluctuation within chained steps, a fraction of the mean speed.
        follow: the share of the hands' velocity the head keeps between steps, the trunk
            leaning over the standing feet (0: it stands still).
    """

    enabled: bool = True
    step_time: float = 0.8  # s
    step_length: float = 0.35  # m
    sway: float = 0.03  # m
    surge: float = 0.15  # fraction
    follow: float = 0.5  # fraction

    def __post_init__(self) -> None:
        for name in ("step_time", "step_length"):
            value = getattr(self, name)
            if not (value > 0 and math.isfinite(value)):
                raise ValueError(f"{name}: expected a positive number, got {value}")
        if not (self.sway >= 0 and math.isfinite(self.sway)):
            raise ValueError(f"sway: expected a number >= 0 (m), got {self.sway}")
        for name in ("surge", "follow"):
            if not 0.0 <= getattr(self, name) < 1.0:
                raise ValueError(
                    f"{name}: expected a fraction in [0, 1), got {getattr(self, name)}"
                )


class HeadMotion:
    """The helmet over a walking body; see the module docstring.

    `update(t, x, y, vx, vy)` takes the body's position (m) and velocity (m/s) each tick and
    returns the helmet's `(x, y, vx, vy)`. Attributes: `steps` (steps taken), `stepping`.
    """

    def __init__(self, config: GaitConfig | None = None) -> None:
        self.config = config or GaitConfig()
        self.steps = 0
        self.stepping = False
        self._t: float | None = None
        self._p = (0.0, 0.0)  # m, the head's position without the sway
        self._u = (0.0, 0.0)  # m/s, its velocity
        self._o = (0.0, 0.0)  # m, the sway offset
        self._side = 1.0  # the side the next step sways to (+1: left of travel)
        self._chain = False  # the step in progress runs on into the next, no pause
        # the step in progress: start time, start position, start and end velocity, the bell's
        # amplitude (vector), start and end sway offsets, duration
        self._t0 = 0.0
        self._p0 = (0.0, 0.0)
        self._v0 = (0.0, 0.0)
        self._v1 = (0.0, 0.0)
        self._k = (0.0, 0.0)
        self._o0 = (0.0, 0.0)
        self._o1 = (0.0, 0.0)

    def reset(self) -> None:
        """Forget the last trial: the head stands over the body at the next `update`."""
        self._t, self.steps, self.stepping = None, 0, False
        self._u, self._o, self._side, self._chain = (0.0, 0.0), (0.0, 0.0), 1.0, False

    def update(
        self, t: float, x: float, y: float, vx: float, vy: float
    ) -> tuple[float, float, float, float]:
        """The helmet's position (m) and velocity (m/s) at time `t` (s), the body at (x, y)
        moving at (vx, vy)."""
        cfg = self.config
        if not cfg.enabled:
            return x, y, vx, vy
        if self._t is None:
            self._t, self._p = t, (x, y)
        dt, self._t = t - self._t, t
        if self.stepping and t - self._t0 >= cfg.step_time - 1e-9:
            self._end_step()
        if not self.stepping:
            T, half = cfg.step_time, 0.5 * cfg.step_length
            ex, ey = x - self._p[0], y - self._p[1]
            chained = self._chain  # the last step ran on into this one
            if chained or math.hypot(ex + 0.5 * T * vx, ey + 0.5 * T * vy) >= half:
                self._start_step(t, ex + T * vx, ey + T * vy, vx, vy)
        if not self.stepping:  # between steps: the trunk leans on with the hands
            k = cfg.follow
            self._p = (self._p[0] + k * vx * dt, self._p[1] + k * vy * dt)
            self._u = (k * vx, k * vy)
            return self._p[0] + self._o[0], self._p[1] + self._o[1], k * vx, k * vy
        return self._during_step(t - self._t0)

    def _start_step(self, t: float, dx: float, dy: float, vx: float, vy: float) -> None:
        """Begin a step of displacement (dx, dy) m; the hands move at (vx, vy) m/s."""
        cfg = self.config
        T = cfg.step_time
        n = math.hypot(dx, dy)
        if n < 1e-9:
            self._u, self._chain = (cfg.follow * vx, cfg.follow * vy), False
            return
        ux, uy = dx / n, dy / n
        # how far the steps chain: 0 (a pause after this step) while the hands cover at most
        # half a step length per step, 1 (continuous walking) from a whole step length on
        chain = min(1.0, max(0.0, 2.0 * math.hypot(vx, vy) * T / cfg.step_length - 1.0))
        end, lean = chain * (1.0 - cfg.surge) * n / T, (1.0 - chain) * cfg.follow
        self._t0, self._p0, self._v0 = t, self._p, self._u
        self._v1 = (end * ux + lean * vx, end * uy + lean * vy)
        self._chain = chain > 0.0
        self._k = (
            dx / T - 0.5 * (self._v0[0] + self._v1[0]),
            dy / T - 0.5 * (self._v0[1] + self._v1[1]),
        )
        s = self._side * cfg.sway
        self._o0, self._o1 = self._o, (-s * uy, s * ux)  # to the side, left of travel for s > 0
        self._side = -self._side
        self.stepping = True
        self.steps += 1

    def _during_step(self, tau: float) -> tuple[float, float, float, float]:
        """The helmet `tau` s into the step: the bell profile plus the sway."""
        T = self.config.step_time
        w = 2.0 * math.pi / T
        s, c = math.sin(w * tau), math.cos(w * tau)
        (v0x, v0y), (v1x, v1y), (kx, ky) = self._v0, self._v1, self._k
        ramp, bell, bell_pos = tau / T, 1.0 - c, tau - s / w
        ux = v0x + (v1x - v0x) * ramp + kx * bell
        uy = v0y + (v1y - v0y) * ramp + ky * bell
        px = self._p0[0] + v0x * tau + (v1x - v0x) * tau * tau / (2.0 * T) + kx * bell_pos
        py = self._p0[1] + v0y * tau + (v1y - v0y) * tau * tau / (2.0 * T) + ky * bell_pos
        self._p, self._u = (px, py), (ux, uy)
        h = math.pi / T
        frac, rate = 0.5 * (1.0 - math.cos(h * tau)), 0.5 * h * math.sin(h * tau)
        (o0x, o0y), (o1x, o1y) = self._o0, self._o1
        self._o = (o0x + (o1x - o0x) * frac, o0y + (o1y - o0y) * frac)
        return px + self._o[0], py + self._o[1], ux + (o1x - o0x) * rate, uy + (o1y - o0y) * rate

    def _end_step(self) -> None:
        """Land the step exactly where it was aimed."""
        T = self.config.step_time
        (v0x, v0y), (v1x, v1y), (kx, ky) = self._v0, self._v1, self._k
        self._p = (
            self._p0[0] + T * (0.5 * (v0x + v1x) + kx),
            self._p0[1] + T * (0.5 * (v0y + v1y) + ky),
        )
        self._u, self._o = self._v1, self._o1
        self.stepping = False


def head_from(overrides: Mapping[str, Mapping[str, Any]]) -> HeadMotion:
    """A `HeadMotion` with the `gait` section of `overrides` applied."""
    return HeadMotion(apply_overrides(GaitConfig(), overrides.get("gait"), "gait"))
