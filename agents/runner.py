"""EpisodeRunner: the one control loop, for tests, batches, the app and the real robot.

Each `step()` is one tick of the driver. Every `control_every`-th tick the agent plans with the
latest observation; between plans its decision is held. The command goes through the safety
layer (when one is given) and then to the driver. Headless runs call `run()`; the app calls
`step()` once per frame. Time comes from the tick counter only.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from agents.protocols import Agent, Driver, Recorder
from agents.types import (
    STOP,
    Decision,
    Event,
    HumanCommand,
    Observation,
    Outcome,
    RobotCommand,
    Tick,
)

if TYPE_CHECKING:
    from scenes.model import Scene


@dataclass(frozen=True, slots=True)
class LoopConfig:
    """Rates and limits of the loop.

    Attributes:
        control_hz: agent planning rate, Hz; the driver's tick rate must be a multiple of it.
        max_time: a trial ends as `timeout` after this long, s.
    """

    control_hz: float = 15.0  # Hz
    max_time: float = 60.0  # s

    def __post_init__(self) -> None:
        if not (self.control_hz > 0 and math.isfinite(self.control_hz)):
            raise ValueError(f"control_hz: expected a positive rate in Hz, got {self.control_hz}")
        if not (self.max_time > 0 and math.isfinite(self.max_time)):
            raise ValueError(f"max_time: expected a positive duration in s, got {self.max_time}")


class SafetyFilter(Protocol):
    """Sits between agent and driver; may change the command and report why.

    `info` is the driver's last info plus `info["loop"]`: `decided` (the agent planned this
    tick), `plan_ms` (that plan's duration, None when held or failed), `events` (this tick's
    events so far, e.g. agent_error / agent_nan), `decision` (the decision's info) and
    `control_period` (s).
    """

    def reset(self, scene: Scene, tick_hz: float) -> None: ...

    def filter(
        self, obs: Observation, cmd: RobotCommand, info: Mapping[str, Any]
    ) -> tuple[RobotCommand, list[Event]]: ...  # noqa: E501


@dataclass
class EpisodeResult:
    """Summary of a finished trial."""

    outcome: Outcome
    ticks: int
    sim_time_s: float
    wall_time_s: float
    recording: str | None = None
    plan_ms: list[float] = field(default_factory=list)
    faults: dict[str, tuple[int, str]] = field(default_factory=dict)  # kind -> (ticks, first)


# events a summary counts: the controller failed, or the safety layer stopped the robot
FAULT_KINDS = ("agent_error", "agent_nan", "plan_overrun", "safety_stop")


def episode_rngs(seed: int) -> tuple[np.random.Generator, np.random.Generator]:
    """Generators for the driver (split further for world, person, noise) and the agent."""
    driver_ss, agent_ss = np.random.SeedSequence(seed).spawn(2)
    return np.random.default_rng(driver_ss), np.random.default_rng(agent_ss)


_NO_TRUTH: Mapping[str, Any] = {}  # read only
_NO_HUMAN = HumanCommand()


def _finite(cmd: RobotCommand) -> bool:
    return math.isfinite(cmd.v) and math.isfinite(cmd.omega)


class EpisodeRunner:
    """Drives `driver` with `agent` for one trial in `scene` from `start`, seeded by `seed`."""

    def __init__(
        self,
        driver: Driver,
        agent: Agent,
        scene: Scene,
        start: str,
        seed: int = 0,
        *,
        loop: LoopConfig | None = None,
        recorder: Recorder | None = None,
        safety: SafetyFilter | None = None,
        meta: dict[str, Any] | None = None,
    ) -> None:
        self.driver, self.agent, self.scene, self.start, self.seed = (
            driver,
            agent,
            scene,
            start,
            seed,
        )
        self.loop = loop or LoopConfig()
        ratio = driver.tick_hz / self.loop.control_hz
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError(
                f"control_hz: expected a divisor of the tick rate {driver.tick_hz} Hz, "
                f"got {self.loop.control_hz} Hz"
            )
        self.control_every = int(round(ratio))
        self.dt = 1.0 / driver.tick_hz
        self.max_ticks = int(math.ceil(self.loop.max_time * driver.tick_hz - 1e-9))
        self.recorder, self.safety, self.meta = recorder, safety, dict(meta or {})
        self.outcome: Outcome | None = None
        self.last_tick: Tick | None = None
        self._i = 0
        self._obs: Observation | None = None
        self._info: dict[str, Any] = {}
        self._start_events: list[Event] = []
        self._decision = Decision(STOP, {})
        self._held_loop: dict[str, Any] = {}
        self._wall0 = 0.0
        self.plan_ms: list[float] = []
        self.faults: dict[str, tuple[int, str]] = {}  # kind -> (events, the first's cause)

    @property
    def done(self) -> bool:
        """True once the trial has an outcome."""
        return self.outcome is not None

    @property
    def observation(self) -> Observation | None:
        """The observation the next `step()` starts from (the agent's next input), or None
        before `reset()`."""
        return self._obs

    @property
    def truth(self) -> Mapping[str, Any]:
        """The driver's ground truth at that observation (empty before `reset()`)."""
        return self._info.get("truth", _NO_TRUTH)

    def reset(self) -> None:
        """Start the trial: reset driver and agent with seeded generators; open the recorder."""
        driver_rng, agent_rng = episode_rngs(self.seed)
        self._obs, self._info = self.driver.reset(self.scene, self.start, driver_rng)
        self.agent.reset(self.scene, self.start, agent_rng)
        if self.safety is not None:
            self.safety.reset(self.scene, self.driver.tick_hz)
        self._i, self.outcome, self.last_tick = 0, None, None
        # what the driver noticed while starting (e.g. the robot away from the start) is
        # recorded with the first tick
        self._start_events = list(self._info.get("events", ()))
        self._decision = Decision(STOP, {})
        self.plan_ms = []
        self.faults = {}
        self._wall0 = time.perf_counter()
        # what the person turned out to be at reset (a participant drawn then): their helmet
        head = self._info.get("human_head")
        if head is not None and isinstance(self.meta.get("human"), dict):
            self.meta["human"]["head"] = head
        if self.recorder is not None:
            self.recorder.open(self.meta)

    def preview(self) -> Tick | None:
        """The state the next `step()` starts from, as a tick that is not recorded (what the
        app draws while a trial waits for its person); None before `reset()`."""
        if self._obs is None:
            return None
        truth = self._info.get("truth", {})
        obs = self._obs
        return Tick(self._i, obs.t, obs, STOP, HumanCommand(), False, {}, truth, (), None)

    def _decide(self, obs: Observation, events: list[Event]) -> Decision:
        t0 = time.perf_counter()
        try:
            decision = self.agent.act(obs)
            # plain floats: a numpy float32 or a 0-d array would not survive the recorder
            cmd = RobotCommand(float(decision.command.v), float(decision.command.omega))
            info = dict(decision.info)
        except Exception as exc:  # the robot must stop, not crash, when a controller fails
            events.append(Event(obs.t, "agent_error", f"{type(exc).__name__}: {exc}"))
            return Decision(STOP, {"error": f"{type(exc).__name__}: {exc}"})
        self.plan_ms.append(1e3 * (time.perf_counter() - t0))
        if not _finite(cmd):
            events.append(Event(obs.t, "agent_nan", f"non-finite command {cmd}"))
            return Decision(STOP, info)
        return Decision(cmd, decision.info)

    def step(self) -> Tick:
        """Advance one tick and return it. After the outcome, returns the final tick again."""
        if self._obs is None:
            raise RuntimeError("EpisodeRunner.step() before reset()")
        if self.outcome is not None and self.last_tick is not None:
            return self.last_tick
        obs, i = self._obs, self._i
        events: list[Event] = self._start_events if i == 0 else []
        decided = i % self.control_every == 0
        if decided:
            n_plans = len(self.plan_ms)
            self._decision = self._decide(obs, events)
            loop = {
                "decided": True,
                "plan_ms": self.plan_ms[-1] if len(self.plan_ms) > n_plans else None,
                "events": tuple(events),
                "decision": self._decision.info,
                "control_period": 1.0 / self.loop.control_hz,
            }
            # between plans only `decided` and `plan_ms` change (no events are added before
            # the safety layer on a held tick): one dict serves them all
            self._held_loop = {**loop, "decided": False, "plan_ms": None, "events": ()}
        else:
            loop = self._held_loop
        cmd, info = self._decision.command, self._info
        if self.safety is not None:
            # the driver's info dict is the loop's from here on: it carries the loop entry
            info["loop"] = loop
            cmd, safety_events = self.safety.filter(obs, cmd, info)
            if safety_events:
                events.extend(safety_events)
        truth = info.get("truth", _NO_TRUTH)
        next_obs, info = self.driver.step(cmd)
        driver_events = info.get("events")
        if driver_events:
            events.extend(driver_events)
        outcome = info.get("outcome")
        if outcome is None and i + 1 >= self.max_ticks:
            outcome = Outcome("timeout", f"no outcome within {self.loop.max_time:g} s", next_obs.t)
        tick = Tick(
            i,
            obs.t,
            obs,
            cmd,
            info.get("human_cmd", _NO_HUMAN),
            decided,
            self._decision.info,
            truth,
            tuple(events) if events else (),
            None,
        )
        if tick.events:
            self._count_faults(tick)
        if self.recorder is not None:
            self.recorder.write(tick)
        self._obs, self._info, self._i = next_obs, info, i + 1
        if outcome is not None:
            self._finish(outcome)
            return self.last_tick or tick
        self.last_tick = tick
        return tick

    def _write(self, tick: Tick) -> None:
        self._count_faults(tick)
        if self.recorder is not None:
            self.recorder.write(tick)

    def _count_faults(self, tick: Tick) -> None:
        for e in tick.events:
            if e.kind in FAULT_KINDS:
                n, first = self.faults.get(e.kind, (0, e.cause))
                self.faults[e.kind] = (n + 1, first)

    def _finish(self, outcome: Outcome) -> None:
        """Record the terminal tick (the state at the outcome) and close the recorder."""
        assert self._obs is not None
        final = Tick(
            self._i,
            self._obs.t,
            self._obs,
            STOP,
            HumanCommand(),
            False,
            self._decision.info,
            self._info.get("truth", {}),
            (Event(outcome.t, outcome.kind, outcome.cause),),
            outcome,
        )
        self.outcome, self.last_tick = outcome, final
        try:
            self._write(final)
        finally:  # close even when the last write fails (disk full): what was written stays
            if self.recorder is not None:
                self.recorder.close(outcome)

    def abort(self, kind: str, cause: str) -> None:
        """End the trial now (operator abort, Ctrl-C, an exception) and close the recording."""
        if self.outcome is None and self._obs is not None:
            self._finish(Outcome(kind, cause, self._obs.t))

    def _abort_quietly(self, exc: BaseException, kind: str, cause: str) -> None:
        """`abort` while `exc` propagates; a failure to record it must not replace `exc`."""
        try:
            self.abort(kind, cause)
        except Exception as second:
            exc.add_note(f"while closing the recording: {type(second).__name__}: {second}")

    def run(self, on_tick: Callable[[Tick], None] | None = None) -> EpisodeResult:
        """Reset and step until an outcome; the recording is closed and the driver released
        on every ending. `on_tick(tick)` is called after each step (an operator console); it
        may call `abort()` to end the trial."""
        try:
            self.reset()
            while self.outcome is None:
                tick = self.step()
                if on_tick is not None:
                    on_tick(tick)
        except KeyboardInterrupt as exc:
            self._abort_quietly(exc, "aborted", "interrupted (Ctrl-C)")
            raise
        except BaseException as exc:
            self._abort_quietly(exc, "error", f"{type(exc).__name__}: {exc}")
            raise
        finally:
            self.driver.close()
        assert self.outcome is not None
        rec = getattr(self.recorder, "path", None)
        return EpisodeResult(
            self.outcome,
            self._i,
            self._i * self.dt,
            time.perf_counter() - self._wall0,
            str(rec) if rec else None,
            list(self.plan_ms),
            dict(self.faults),
        )
