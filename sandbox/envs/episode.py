"""One environment's trials: built by `sandbox.trial.build_trial`, stepped by the one
`EpisodeRunner`, with the learner's actions handed to it through an `Agent` (the robot's side)
or a `HumanInput` (the person's side) that returns them.

`Episode` is what the Gymnasium and PettingZoo environments share: it builds the trial of each
reset (recorded when a `record_dir` is given, as every front end records), advances it by one
environment step (`ticks_per_step` ticks: a control period by default), and turns what happened
into the reward, the flags and the info. Nothing here is a second control loop: the runner
decides, filters through the safety layer, steps the simulator and records as in `rollout`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from agents.geometry import segment_distance
from agents.recording import SMALL, Recording, load_recording
from agents.registry import make_agent, make_human, section_config
from agents.runner import EpisodeRunner
from agents.types import (
    OBSERVATION_COLUMNS,
    STOP,
    Decision,
    Event,
    HumanCommand,
    Observation,
    Outcome,
    RobotCommand,
    Tick,
)
from sandbox.envs.belief import BeliefObserver, reported_belief
from sandbox.envs.settings import EnvSettings, checked_start
from sandbox.trial import build_trial
from scenes.loader import load_scene
from scenes.model import Scene

__all__ = ["EnvAgent", "EnvPerson", "Episode", "StepResult"]

_NO_INFO: Mapping[str, Any] = {}


class EnvAgent:
    """The robot's side of an environment: an `Agent` whose decision is the learner's action
    (held for the control period, as any decision)."""

    name = "env"
    config = None

    def __init__(self) -> None:
        self.command = STOP

    def reset(self, scene: Scene, start: str, rng: np.random.Generator) -> None:
        """A new episode: stand still until the first action."""
        self.command = STOP

    def act(self, obs: Observation) -> Decision:
        """The learner's latest action."""
        return Decision(self.command, _NO_INFO)


class EnvPerson:
    """The person's side of an environment: a `HumanInput` that walks as the learner says."""

    name = "env"
    config = None

    def __init__(self) -> None:
        self.command = HumanCommand()

    def reset(self, scene: Scene, start: str, rng: np.random.Generator) -> None:
        """A new episode: stand still until the first action."""
        self.command = HumanCommand()

    def read(self, obs: Observation) -> HumanCommand:
        """The learner's latest action, m/s."""
        return self.command


class _Tap:
    """The runner's recorder: passes ticks on to the run-directory recorder (if any), keeps
    the events of the current step and, for the metrics, the ticks."""

    def __init__(self, inner: Any, keep: bool) -> None:
        self.inner, self.keep = inner, keep
        self.ticks: list[Tick] = []
        self.events: list[Event] = []
        self.meta: dict[str, Any] = {}

    def open(self, meta: dict[str, Any]) -> None:
        self.meta = meta
        if self.inner is not None:
            self.inner.open(meta)

    def write(self, tick: Tick) -> None:
        if self.keep:
            self.ticks.append(tick)
        if tick.events:
            self.events.extend(tick.events)
        if self.inner is not None:
            self.inner.write(tick)

    def close(self, outcome: Outcome | None) -> None:
        if self.inner is not None:
            self.inner.close(outcome)


@dataclass
class StepResult:
    """What one environment step did: the next observation, the reward, the flags, the info."""

    obs: Observation
    reward: float
    terminated: bool
    truncated: bool
    info: dict[str, Any] = field(default_factory=dict)


def goal_distance(truth: Mapping[str, Any], goal: tuple[float, float]) -> float:
    """Distance (m) from the stick's centre line (ground truth) to the goal."""
    ax, ay, bx, by = truth["stick_ends"]
    return segment_distance(ax, ay, bx, by, goal[0], goal[1])


class Episode:
    """The trials of one configured environment (see the module docstring).

    Args:
        settings: the checked config. record_dir: record every episode under this folder.
    """

    def __init__(self, settings: EnvSettings, record_dir: str | None = None) -> None:
        self.settings, self.record_dir = settings, record_dir
        spec, role = settings.spec, settings.role
        self.scene = load_scene(spec.scene)
        checked_start(self.scene, settings.starts)
        ov = spec.overrides
        self.world = section_config("world", ov)
        self.icmpc = section_config("icmpc", ov)  # the robot's limits (the action space)
        self.robot: Any = EnvAgent() if role in ("robot", "both") else make_agent(spec.robot, ov)
        self.person: Any = EnvPerson() if role in ("person", "both") else make_human(spec.human, ov)
        self.observer = None
        if settings.belief and isinstance(self.robot, EnvAgent):
            self.observer = BeliefObserver(self.scene, self.icmpc.profile)
        # build and start one trial unrecorded: a bad setting or a controller that refuses the
        # scene is an error now, before any episode is recorded
        dry = self._build(spec.seed, settings.starts[0], None)
        dry.reset()
        dry.driver.close()
        self.tick_hz = float(dry.driver.tick_hz)
        self.control_every = dry.control_every
        self.ticks_per_step = settings.ticks_per_step or dry.control_every
        self.runner: EpisodeRunner | None = None
        self._tap = _Tap(None, False)
        self._distance = 0.0
        self.ticks = 0  # ticks of the current episode
        self.belief: dict[str, Any] | None = None

    def _build(self, seed: int, start: str, out: str | None) -> EpisodeRunner:
        spec = self.settings.spec.but(seed=seed, start=start, out=out)
        return build_trial(spec, scene=self.scene, agent=self.robot, human=self.person)

    @property
    def running(self) -> bool:
        """True between a reset and the episode's outcome."""
        return self.runner is not None and self.runner.outcome is None

    def reset(self, seed: int, start: str) -> tuple[Observation, dict[str, Any]]:
        """Start an episode (an unfinished one before it is recorded as aborted)."""
        self.close("aborted", "the environment was reset before the episode ended")
        runner = self._build(seed, start, self.record_dir)
        keep = self.settings.metrics and self.record_dir is None
        self._tap = _Tap(runner.recorder, keep)
        runner.recorder = self._tap
        runner.reset()
        self.runner = runner
        obs = runner.observation
        assert obs is not None
        self._distance = goal_distance(runner.truth, self.scene.goal)
        self.belief = None
        if self.observer is not None:
            self.observer.reset()
            self.belief = self.observer.update(obs)
        self.ticks = 0
        info = {
            "t": obs.t,
            "seed": seed,
            "start": start,
            "goal_distance": self._distance,
            "belief": self.belief,
        }
        return obs, info

    def step(
        self, robot_cmd: RobotCommand | None = None, person_cmd: HumanCommand | None = None
    ) -> StepResult:
        """Hand the actions to the trial and run `ticks_per_step` ticks (fewer at the end)."""
        runner = self.runner
        if runner is None or runner.outcome is not None:
            raise RuntimeError("step() after the episode ended (or before reset()): reset first")
        if robot_cmd is not None:
            self.robot.command = robot_cmd
        if person_cmd is not None:
            self.person.command = person_cmd
        tap = self._tap
        tap.events = []
        n = 0
        tick = None
        while n < self.ticks_per_step and runner.outcome is None:
            tick = runner.step()
            n += 1
        self.ticks += n
        obs = runner.observation
        assert obs is not None and tick is not None
        d = goal_distance(runner.truth, self.scene.goal)
        dt = n / self.tick_hz
        w = self.settings.reward
        reward = w.progress * (self._distance - d) + w.time * dt
        self._distance = d
        if self.observer is not None:
            self.belief = self.observer.update(obs)
        else:
            self.belief = reported_belief(tick.info)
        if self.belief is not None and w.entropy:
            reward += w.entropy * self.belief["entropy_bits"] * dt
        outcome = runner.outcome
        info: dict[str, Any] = {
            "t": obs.t,
            "outcome": None,
            "cause": None,
            "goal_distance": d,
            "belief": self.belief,
            "events": [(e.t, e.kind, e.cause) for e in tap.events],
        }
        terminated = truncated = False
        if outcome is not None:
            reward += w.outcome(outcome.kind)
            truncated = outcome.kind == "timeout"
            terminated = not truncated
            info.update(outcome=outcome.kind, cause=outcome.cause, success=outcome.success)
            info.update(self._summary(runner))
        return StepResult(obs, float(reward), terminated, truncated, info)

    def _summary(self, runner: EpisodeRunner) -> dict[str, Any]:
        """The episode's end: its recording and the study's metrics."""
        from sandbox.analysis.metrics import trial_metrics

        path = getattr(self._tap.inner, "path", None)
        out: dict[str, Any] = {"ticks": self.ticks, "recording": str(path) if path else None}
        if self.settings.metrics:
            rec = load_recording(path) if path else recording_of(self._tap.ticks, self._tap.meta)
            out["metrics"] = trial_metrics(rec, self.scene)
        return out

    def current_tick(self) -> Tick | None:
        """The state now as a tick (for drawing), or None before a reset."""
        runner = self.runner
        if runner is None or runner.observation is None:
            return None
        last = runner.last_tick
        obs = runner.observation
        info = last.info if last is not None else _NO_INFO
        cmd = last.robot_cmd if last is not None else STOP
        hum = last.human_cmd if last is not None else HumanCommand()
        return Tick(self.ticks, obs.t, obs, cmd, hum, False, info, runner.truth)

    def close(self, kind: str = "aborted", cause: str = "the environment was closed") -> None:
        """End an unfinished episode (recorded with `kind` and `cause`) and free the world."""
        runner = self.runner
        if runner is not None:
            if runner.outcome is None:
                runner.abort(kind, cause)
            runner.driver.close()
        self.runner = None


def _number_rows(values: list[Any]) -> np.ndarray | None:
    """Rows of a decision-info entry as floats, or None when it is not numbers."""
    try:
        arr = np.array(values, dtype=float)
    except (TypeError, ValueError):
        return None
    return arr if arr.ndim >= 1 and arr[0:1].size <= SMALL else None


def recording_of(ticks: list[Tick], meta: Mapping[str, Any]) -> Recording:
    """The ticks of an unrecorded episode as a `Recording` (what `load_recording` would read,
    unrounded), for `sandbox.analysis.metrics`."""
    from pathlib import Path

    decided = [t for t in ticks if t.decided]
    keys = sorted({k for t in decided for k, v in t.info.items() if not isinstance(v, str)})
    agent = {}
    for k in keys:
        rows = _number_rows([t.info.get(k, math.nan) for t in decided])
        if rows is not None:
            agent[k] = rows
    truth_keys = sorted({k for t in ticks for k in t.truth})
    outcome = next((t.outcome for t in reversed(ticks) if t.outcome is not None), None)
    return Recording(
        path=Path("."),
        meta={**meta, "columns": {"obs": list(OBSERVATION_COLUMNS)}},
        t=np.array([t.t for t in ticks], dtype=float),
        obs=np.array([t.obs.as_row() for t in ticks], dtype=float).reshape(len(ticks), -1),
        robot_cmd=np.array([(t.robot_cmd.v, t.robot_cmd.omega) for t in ticks]).reshape(-1, 2),
        human_cmd=np.array([(t.human_cmd.vx, t.human_cmd.vy) for t in ticks]).reshape(-1, 2),
        decided=np.array([t.decided for t in ticks], dtype=bool),
        truth={k: np.array([t.truth.get(k) for t in ticks], dtype=float) for k in truth_keys},
        agent=agent,
        agent_t=np.array([t.t for t in decided], dtype=float),
        events=[e for t in ticks for e in t.events],
        outcome=outcome,
    )
