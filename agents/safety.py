"""The safety layer between every agent and every driver, in the simulator and on the Stretch.

`SafetyLayer` implements the runner's `SafetyFilter` hook. Each tick it either passes a bounded
version of the agent's command or sends a zero command, and it records why:

* bounds (every tick, silently counted in `stats`): v and omega clamped to the robot's limits;
  when a wheel would exceed its speed limit both v and omega are scaled by the same factor, so
  the commanded curvature omega/v is kept; the change from the previous command is limited to
  the acceleration limits, moving along the straight line in (v, omega) so curvature is kept too;
* stops (a zero command, with an `Event(t, "safety_stop", "<reason>: <detail>")` when a reason
  starts and `Event(t, "safety_resume", ...)` when all have cleared):
  `stale_mocap` / `stale_odom` (obs.mocap_age / obs.odom_age above `max_data_age`),
  `bad_observation` (a non-finite observation), `geofence` (see below),
  `agent_error` / `agent_nan` (the runner's events for this decision, or a non-finite
  command), `plan_overrun` (only with `overrun = "enforce"`), `runstop` (the driver's
  `info["runstop"]`) and `operator_stop` (`request_stop(cause)`, latched until `resume()`).

Plan deadlines: a plan that took longer than the control period (`info["loop"]["plan_ms"]` from
the runner, else `Decision.info["plan_ms"]`) is always recorded as an `Event(t, "plan_overrun",
...)`. With `overrun = "record"` (the simulator's default) the command is left alone, so a
loaded machine never changes a simulated trajectory; with `"enforce"` (the robot's default) the
decision is replaced by a zero command until the next plan.

The geofence watches the base centre and both stick ends. Once one of them is closer to the
workspace edge than its margin (`geofence_margin` for the stick, `base_margin` for the base),
or past the edge, only commands that do not carry it further out pass: the points are
predicted 0.1 s ahead under the command, with the wrist held (`agents.geofence`). The robot stops
moving outward, but it can still turn and drive back in; a robot that never reverses would
otherwise be frozen at the edge for good. A command refused only by the geofence keeps its
turn: if turning in place at its omega carries nothing further out, the robot turns in place
(event `geofence_turn` when that starts), so a planner that keeps asking to drive on at the
edge still comes round; otherwise it stops.

After a stop the limiter restarts from zero, so the robot resumes under the acceleration limit.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from agents.geofence import free_check, geofence
from agents.types import STOP, Event, Observation, RobotCommand

if TYPE_CHECKING:
    from scenes.model import Scene

OVERRUN_MODES = ("record", "enforce", "ignore")
_NO_LOOP: Mapping[str, Any] = {}  # read only
DECISION_FAULTS = ("agent_error", "agent_nan", "plan_overrun")


@dataclass(frozen=True, slots=True)
class SafetyConfig:
    """Limits of the safety layer (section `safety` of `--set`).

    Attributes:
        enabled: False runs trials without the layer (the simulator only).
        v_min, v_max: forward speed range, m/s (the study's Stretch never reverses).
        omega_max: turn rate limit, rad/s (symmetric).
        accel_max: limit on the change of v per second, m/s^2 (the Stretch's "max" profile).
        alpha_max: limit on the change of omega per second, rad/s^2 (accel_max on each wheel).
        wheel_separation: m. wheel_speed_max: m/s per wheel.
        geofence_margin: the stick ends stay this far inside the workspace, m.
        base_margin: the base centre stays this far inside the workspace, m.
        max_data_age: older motion capture or odometry stops the robot, s.
        overrun: "record", "enforce" or "ignore" a plan slower than the control period.
        deadline_ms: plan deadline, ms (0 = the control period).
    """

    enabled: bool = True
    v_min: float = 0.0  # m/s
    v_max: float = 0.3  # m/s
    omega_max: float = 1.0  # rad/s
    accel_max: float = 0.3  # m/s^2
    alpha_max: float = 1.9  # rad/s^2, 2 * 0.3 m/s^2 / 0.3153 m
    wheel_separation: float = 0.3153  # m
    wheel_speed_max: float = 0.3  # m/s
    geofence_margin: float = 0.05  # m
    base_margin: float = 0.0  # m
    max_data_age: float = 0.2  # s
    overrun: str = "record"
    deadline_ms: float = 0.0  # ms, 0 = the control period

    def __post_init__(self) -> None:
        positive = ("omega_max", "accel_max", "alpha_max", "wheel_separation", "wheel_speed_max")
        for name in positive + ("max_data_age",):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name}: expected a positive number, got {value}")
        if not (math.isfinite(self.v_min) and math.isfinite(self.v_max)) or self.v_min > self.v_max:
            raise ValueError(
                f"v_min, v_max: expected v_min <= v_max, got {self.v_min}, {self.v_max}"
            )
        for name in ("geofence_margin", "base_margin"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name}: expected >= 0 m, got {value}")
        if not (math.isfinite(self.deadline_ms) and self.deadline_ms >= 0):
            raise ValueError(f"deadline_ms: expected >= 0 ms, got {self.deadline_ms}")
        if self.overrun not in OVERRUN_MODES:
            raise ValueError(
                f"overrun: expected one of {', '.join(OVERRUN_MODES)}, got {self.overrun!r}"
            )


class SafetyLayer:
    """The `SafetyFilter` of the runner: bounds every command and stops on every fault.

    Attributes:
        config: the limits.
        active: reason -> detail of the stops in force at the last tick (empty when moving).
        stats: counts of ticks that were clamped, wheel-scaled, acceleration-limited, stopped.
    """

    def __init__(self, config: SafetyConfig | None = None) -> None:
        self.config = config or SafetyConfig()
        self.active: dict[str, str] = {}
        self.stats: dict[str, int] = {}
        self._scene: Scene | None = None
        self._dt = 1.0 / 15.0
        self._prev = STOP
        self._decision_faults: dict[str, str] = {}
        self._operator: str | None = None
        self._turning = False
        self._passed: RobotCommand | None = None  # the last command `_bound` left untouched
        self._free: Callable[[tuple[float, float, float], float], bool] | None = None
        self._limits = self._bound_constants()

    # -- operator ----------------------------------------------------------------------------
    def request_stop(self, cause: str = "operator stop key") -> None:
        """Latch a zero command until `resume()` (safe to call from another thread)."""
        self._operator = cause or "operator stop"

    def resume(self) -> None:
        """Release the operator stop; other stop reasons still apply."""
        self._operator = None

    @property
    def stopped_by_operator(self) -> bool:
        """True while the operator stop is latched."""
        return self._operator is not None

    # -- SafetyFilter ------------------------------------------------------------------------
    def reset(self, scene: Scene, tick_hz: float) -> None:
        """Start a trial in `scene` with commands held for 1/tick_hz s each."""
        self._scene, self._dt = scene, 1.0 / tick_hz
        cfg = self.config
        self._free = free_check(scene, cfg.base_margin, cfg.geofence_margin)
        self._limits = self._bound_constants()
        self._prev, self._passed = STOP, None
        self.active, self._decision_faults, self._turning = {}, {}, False
        self.stats = dict.fromkeys(
            ("ticks", "clamped", "wheel_scaled", "accel_limited", "stopped", "fence_turns"), 0
        )

    def filter(
        self, obs: Observation, cmd: RobotCommand, info: Mapping[str, Any]
    ) -> tuple[RobotCommand, list[Event]]:
        """The command to send and the events of this tick.

        Args:
            obs: the observation the agent planned with.
            cmd: the agent's (held) command.
            info: the driver's last info (`"runstop"`), with the runner's `"loop"` entry:
                `decided`, `plan_ms`, `events` (this tick's), `decision` (its info),
                `control_period` (s).
        """
        events: list[Event] = []
        self.stats["ticks"] = self.stats.get("ticks", 0) + 1
        loop = info.get("loop") or _NO_LOOP
        if loop.get("decided", True):
            self._decision_faults = self._judge_decision(obs, loop, events)
        if not (
            self._decision_faults or self.active or self._turning or self._operator is not None
        ) and self._clear(obs, cmd, info):  # the usual tick: moving, and no reason to stop
            self._prev = out = self._bound(cmd)
            return out, events
        reasons = self._reasons(obs, cmd, info)
        turn = None
        if reasons and len(reasons) == 1 and "geofence" in reasons:
            turn = self._fence_turn(obs, cmd)
        if turn is not None:
            if not self._turning:
                events.append(
                    Event(
                        obs.t,
                        "geofence_turn",
                        f"{reasons['geofence']}: turning in place at {cmd.omega:+.2f} rad/s",
                    )
                )
            reasons = {}
        self._turning = turn is not None
        if reasons:
            for r in reasons:
                if r not in self.active:
                    events.append(Event(obs.t, "safety_stop", f"{r}: {reasons[r]}"))
        elif self.active:
            events.append(Event(obs.t, "safety_resume", "cleared: " + ", ".join(self.active)))
        self.active = reasons
        if reasons:
            self.stats["stopped"] += 1
            self._prev = STOP
            return STOP, events
        if turn is not None:  # no forward speed at all: a ramp down would carry it out
            self.stats["fence_turns"] += 1
            out = RobotCommand(0.0, self._bound(turn).omega)
        else:
            out = self._bound(cmd)
        self._prev = out
        return out, events

    def _fence_turn(self, obs: Observation, cmd: RobotCommand) -> RobotCommand | None:
        """The turn in place at `cmd`'s omega when it carries nothing further out, else None."""
        if not (math.isfinite(cmd.omega) and abs(cmd.omega) > 1e-3):
            return None
        turn = RobotCommand(0.0, cmd.omega)
        return turn if self._fence(obs, turn) is None else None

    # -- internals ---------------------------------------------------------------------------
    def _clear(self, obs: Observation, cmd: RobotCommand, info: Mapping[str, Any]) -> bool:
        """True when none of `_reasons` but the decision's faults and the operator's stop can
        apply (a finite command and observation, fresh data, no runstop, every watched point
        clear of the edge); False when one may."""
        (rx, ry, rth), (v, w), (hx, hy, hth), (hvx, hvy) = (
            obs.tf_map_robot,
            obs.v_robot,
            obs.tf_map_human,
            obs.v_map_human,
        )
        max_age, free = self.config.max_data_age, self._free
        return (
            math.isfinite(cmd.v + cmd.omega)
            and math.isfinite(rx + ry + rth + v + w + obs.wrist_yaw + hx + hy + hth + hvx + hvy)
            and obs.mocap_age <= max_age
            and obs.odom_age <= max_age
            and not info.get("runstop")
            and free is not None
            and free(obs.tf_map_robot, obs.wrist_yaw)
        )

    def _reasons(
        self, obs: Observation, cmd: RobotCommand, info: Mapping[str, Any]
    ) -> dict[str, str]:
        """Every reason to stop this tick (the decision's faults judged already)."""
        cfg = self.config
        reasons = dict(self._decision_faults) if self._decision_faults else {}
        if not math.isfinite(cmd.v + cmd.omega):
            reasons.setdefault("agent_nan", f"non-finite command ({cmd.v}, {cmd.omega})")
        (rx, ry, rth), (v, w), (hx, hy, hth), (hvx, hvy) = (
            obs.tf_map_robot,
            obs.v_robot,
            obs.tf_map_human,
            obs.v_map_human,
        )
        # a sum is NaN or inf as soon as one term is (values near 1e308 would overflow it, and
        # no observation in metres is that large)
        finite = math.isfinite(rx + ry + rth + v + w + obs.wrist_yaw + hx + hy + hth + hvx + hvy)
        if not finite:
            reasons["bad_observation"] = "non-finite value in the observation"
        if not obs.mocap_age <= cfg.max_data_age:
            reasons["stale_mocap"] = (
                f"motion capture {obs.mocap_age:.2f} s old (limit {cfg.max_data_age:.2f} s)"
            )
        if not obs.odom_age <= cfg.max_data_age:
            reasons["stale_odom"] = (
                f"odometry {obs.odom_age:.2f} s old (limit {cfg.max_data_age:.2f} s)"
            )
        if info.get("runstop"):
            reasons["runstop"] = "the robot's runstop is pressed"
        free = self._free
        if finite and (free is None or not free(obs.tf_map_robot, obs.wrist_yaw)):
            fence = self._fence(obs, cmd)  # a point near the edge: does the command carry it out?
            if fence:
                reasons["geofence"] = fence
        if self._operator is not None:
            reasons["operator_stop"] = self._operator
        return reasons

    def _judge_decision(
        self, obs: Observation, loop: Mapping[str, Any], events: list[Event]
    ) -> dict[str, str]:
        """Faults of a fresh decision; they hold until the next plan."""
        faults: dict[str, str] = {}
        for e in loop.get("events", ()):
            if e.kind in ("agent_error", "agent_nan"):
                faults[e.kind] = e.cause
        plan_ms = loop.get("plan_ms")
        if plan_ms is None:
            plan_ms = (loop.get("decision") or {}).get("plan_ms")
        if plan_ms is None or self.config.overrun == "ignore":
            return faults
        period = float(loop.get("control_period", self._dt))
        deadline = self.config.deadline_ms or 1e3 * period
        if float(plan_ms) > deadline:
            text = f"plan took {float(plan_ms):.1f} ms, deadline {deadline:.1f} ms"
            events.append(Event(obs.t, "plan_overrun", f"{text} ({self.config.overrun})"))
            if self.config.overrun == "enforce":
                faults["plan_overrun"] = text
        return faults

    def _fence(self, obs: Observation, cmd: RobotCommand) -> str | None:
        if self._scene is None:
            return None
        cfg = self.config
        return geofence(self._scene, obs, cmd, cfg.base_margin, cfg.geofence_margin)

    def _bound_constants(self) -> tuple[float, ...]:
        """The limits `_bound` applies, as plain floats, computed as it computed them."""
        cfg = self.config
        return (
            cfg.v_min,
            cfg.v_max,
            -cfg.omega_max,
            cfg.omega_max,
            0.5 * cfg.wheel_separation,
            cfg.wheel_speed_max,
            cfg.accel_max * self._dt,
            cfg.alpha_max * self._dt,
        )

    def _bound(self, cmd: RobotCommand) -> RobotCommand:
        """Clamp, scale for the wheels keeping curvature, then limit the change."""
        if cmd is self._passed and cmd is self._prev:  # held, and passed as it was last tick
            return cmd
        st = self.stats
        v_lo, v_hi, w_lo, w_hi, half_sep, wheel_max, dv_max, dw_max = self._limits
        v, w = cmd.v, cmd.omega  # min(max(x, lo), hi), written out
        v = v_lo if v_lo > v else v
        v = v_hi if v_hi < v else v
        w = w_lo if w_lo > w else w
        w = w_hi if w_hi < w else w
        changed = v != cmd.v or w != cmd.omega
        if changed:
            st["clamped"] += 1
        half = half_sep * abs(w)
        wheel = max(abs(v - half), abs(v + half))
        if wheel > wheel_max:
            k = wheel_max / wheel
            v, w = v * k, w * k
            st["wheel_scaled"] += 1
            changed = True
        prev = self._prev
        dv, dw = v - prev.v, w - prev.omega
        k = 1.0
        if abs(dv) > dv_max:
            k = dv_max / abs(dv)
        if abs(dw) > dw_max:
            k = min(k, dw_max / abs(dw))
        if k < 1.0:
            v, w = prev.v + k * dv, prev.omega + k * dw
            st["accel_limited"] += 1
        elif v == cmd.v and w == cmd.omega:  # within every bound: the same command
            if not changed:  # sent again next tick as prev, it passes the same way, uncounted
                self._passed = cmd
            return cmd
        return RobotCommand(v, w)
