"""The one control loop, driven by small fakes (no physics): planning rate, held decisions,
failing and NaN agents, timeouts, the terminal tick, and endings by exception or Ctrl-C."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from agents.recording import RunRecorder, load_recording
from agents.runner import EpisodeRunner, LoopConfig, episode_rngs
from agents.types import STOP, Decision, Event, HumanCommand, Observation, Outcome, RobotCommand
from scenes.loader import load_scene

SCENE = load_scene("lab")


def obs_at(n: int, hz: float) -> Observation:
    t = n / hz
    return Observation(t, (t, 0.0, 0.0), (0.0, 0.0), 0.0, (0.0, 1.0, 0.0), (0.0, 0.0))


class FakeDriver:
    """Ticks at `tick_hz`; reports `outcome_at` (a tick count) and raises `error` at `fail_at`."""

    def __init__(self, tick_hz: float = 60.0, outcome_at: int | None = None) -> None:
        self.tick_hz, self.outcome_at = tick_hz, outcome_at
        self.fail_at: int | None = None
        self.error: BaseException = RuntimeError("the world broke")
        self.n, self.cmds, self.closed, self.rng = 0, [], 0, None

    def reset(self, scene: Any, start: str, rng: np.random.Generator) -> tuple[Observation, dict]:
        self.n, self.cmds, self.rng = 0, [], rng
        return obs_at(0, self.tick_hz), {"truth": {"n": 0}, "events": [], "outcome": None}

    def step(self, cmd: RobotCommand) -> tuple[Observation, dict]:
        if self.fail_at is not None and self.n == self.fail_at:
            raise self.error
        self.cmds.append(cmd)
        self.n += 1
        obs = obs_at(self.n, self.tick_hz)
        outcome = None
        if self.outcome_at is not None and self.n == self.outcome_at:
            outcome = Outcome("goal", "the stick reached the goal", obs.t)
        events = [Event(obs.t, "contact", "stick touched the goal")] if outcome else []
        info = {"truth": {"n": self.n}, "events": events, "outcome": outcome}
        return obs, {**info, "human_cmd": HumanCommand(0.0, -1.0)}

    def close(self) -> None:
        self.closed += 1


class FakeAgent:
    """Counts its plans and commands v = plan number; `script` may replace a plan's answer."""

    name = "fake"

    def __init__(self, script: dict[int, Any] | None = None) -> None:
        self.script, self.seen = script or {}, []

    def reset(self, scene: Any, start: str, rng: np.random.Generator) -> None:
        self.seen = []

    def act(self, obs: Observation) -> Decision:
        k = len(self.seen)
        self.seen.append(obs.t)
        answer = self.script.get(k)
        if isinstance(answer, BaseException):
            raise answer
        if answer is not None:
            return answer
        return Decision(RobotCommand(0.01 * (k + 1), 0.0), {"plan": float(k)})


def runner(
    driver: FakeDriver, agent: FakeAgent, max_time: float = 60.0, **kw: Any
) -> EpisodeRunner:
    return EpisodeRunner(driver, agent, SCENE, "side", 0, loop=LoopConfig(15.0, max_time), **kw)


def test_plans_every_control_tick_and_holds_the_decision() -> None:
    driver, agent = FakeDriver(), FakeAgent()
    r = runner(driver, agent, max_time=1.0)
    r.reset()
    ticks = [r.step() for _ in range(12)]
    assert r.control_every == 4
    assert [t.decided for t in ticks] == [i % 4 == 0 for i in range(12)]
    assert agent.seen == pytest.approx([0.0, 4 / 60, 8 / 60])  # planned on the latest observation
    assert [c.v for c in driver.cmds] == [0.01] * 4 + [0.02] * 4 + [0.03] * 4
    assert [t.info["plan"] for t in ticks] == [0.0] * 4 + [1.0] * 4 + [2.0] * 4
    assert ticks[5].robot_cmd == RobotCommand(0.02, 0.0)
    assert ticks[5].human_cmd == HumanCommand(0.0, -1.0) and ticks[5].truth == {"n": 5}


def test_control_rate_must_divide_the_tick_rate() -> None:
    with pytest.raises(ValueError, match="control_hz: expected a divisor of the tick rate 60"):
        EpisodeRunner(FakeDriver(), FakeAgent(), SCENE, "side", loop=LoopConfig(control_hz=25.0))


def test_agent_exception_stops_the_robot_and_the_trial_goes_on() -> None:
    driver, agent = FakeDriver(outcome_at=20), FakeAgent({1: ZeroDivisionError("bad plan")})
    result = runner(driver, agent).run()
    assert result.outcome.kind == "goal" and result.ticks == 20
    assert driver.cmds[4:8] == [STOP] * 4  # the failed plan's ticks
    assert driver.cmds[8].v == pytest.approx(0.03)  # the next plan drives again
    assert len(agent.seen) == 5
    # the result counts the failure for the summary, with the first cause
    assert result.faults == {"agent_error": (1, "ZeroDivisionError: bad plan")}


@pytest.mark.parametrize(
    "bad",
    [
        Decision(RobotCommand(math.nan, 0.0)),
        Decision(RobotCommand(0.1, math.inf), {"why": 1.0}),
    ],
)
def test_non_finite_command_becomes_stop_with_an_event(bad: Decision) -> None:
    driver = FakeDriver()
    r = runner(driver, FakeAgent({0: bad}), max_time=0.2)
    r.reset()
    first = r.step()
    assert first.robot_cmd == STOP and driver.cmds == [STOP]
    assert [e.kind for e in first.events] == ["agent_nan"]


def test_an_answer_that_is_not_a_decision_is_an_agent_error() -> None:
    r = runner(FakeDriver(), FakeAgent({0: RobotCommand(0.1, 0.0)}), max_time=0.2)
    r.reset()
    first = r.step()
    assert first.robot_cmd == STOP
    assert first.events[0].kind == "agent_error" and "AttributeError" in first.events[0].cause


def test_numpy_commands_become_plain_floats(recordings_dir: Path) -> None:
    cmd = RobotCommand(np.float32(0.25), np.array(0.5))  # type: ignore[arg-type]
    rec = RunRecorder(recordings_dir, "np")
    result = runner(FakeDriver(), FakeAgent({0: Decision(cmd)}), max_time=0.1, recorder=rec).run()
    loaded = load_recording(result.recording or "")
    assert loaded.robot_cmd[0].tolist() == [0.25, 0.5]


def test_timeout_at_max_time_and_the_terminal_tick() -> None:
    ticks: list = []
    driver = FakeDriver()
    result = runner(driver, FakeAgent(), max_time=1.0).run(on_tick=ticks.append)
    assert result.outcome == Outcome("timeout", "no outcome within 1 s", pytest.approx(1.0))
    assert result.ticks == 60 and driver.n == 60
    assert result.sim_time_s == pytest.approx(1.0) and driver.closed == 1
    final = ticks[-1]
    assert final.outcome is result.outcome and final.i == 60 and final.t == pytest.approx(1.0)
    assert final.robot_cmd == STOP and [e.kind for e in final.events] == ["timeout"]
    assert all(t.outcome is None for t in ticks[:-1])


def test_world_outcome_ends_the_trial_and_step_then_holds() -> None:
    driver = FakeDriver(outcome_at=7)
    r = runner(driver, FakeAgent())
    r.reset()
    ticks = [r.step() for _ in range(7)]
    assert r.done and ticks[-1].outcome is not None and ticks[-1].outcome.kind == "goal"
    assert ticks[-1].truth == {"n": 7}  # the state at the outcome
    assert r.step() is ticks[-1] and driver.n == 7  # no further steps


def test_episode_rngs_are_seeded_and_independent() -> None:
    a1, b1 = episode_rngs(3)
    a2, b2 = episode_rngs(3)
    assert a1.random() == a2.random() and b1.random() == b2.random()
    assert episode_rngs(3)[0].random() != episode_rngs(3)[1].random()
    assert episode_rngs(3)[0].random() != episode_rngs(4)[0].random()


@pytest.mark.parametrize(
    ("error", "kind"),
    [(RuntimeError("the world broke"), "error"), (KeyboardInterrupt(), "aborted")],
)
def test_run_closes_the_recording_on_an_exception(
    recordings_dir: Path, error: BaseException, kind: str
) -> None:
    driver = FakeDriver()
    driver.fail_at, driver.error = 10, error
    rec = RunRecorder(recordings_dir, "crash")
    r = runner(driver, FakeAgent(), recorder=rec, meta={"scene": "lab"})
    with pytest.raises(type(error)):
        r.run()
    assert driver.closed == 1 and r.outcome is not None and r.outcome.kind == kind
    assert rec.path is not None
    loaded = load_recording(rec.path)
    assert loaded.meta["outcome"]["kind"] == kind and loaded.meta["scene"] == "lab"
    assert loaded.outcome is not None and loaded.outcome.kind == kind
    assert len(loaded.t) == 11  # ticks 0..9 and the terminal tick
    np.testing.assert_allclose(loaded.t, np.arange(11) / 60, atol=1e-9)
    assert loaded.robot_cmd[:4, 0].tolist() == [0.01] * 4


def test_a_failing_recorder_does_not_hide_the_original_error() -> None:
    class Broken:
        path = None

        def open(self, meta: dict) -> None: ...

        def write(self, tick: Any) -> None:
            raise OSError("disk full")

        def close(self, outcome: Any) -> None:
            self.closed = outcome

    rec = Broken()
    r = runner(FakeDriver(), FakeAgent(), recorder=rec)
    with pytest.raises(OSError, match="disk full") as info:
        r.run()
    assert rec.closed.kind == "error"  # closed although its last write failed too
    assert any("while closing the recording" in n for n in info.value.__notes__)


def test_reset_failure_releases_the_driver() -> None:
    class BadAgent(FakeAgent):
        def reset(self, scene: Any, start: str, rng: np.random.Generator) -> None:
            raise ValueError("no such map")

    driver = FakeDriver()
    with pytest.raises(ValueError, match="no such map"):
        runner(driver, BadAgent()).run()
    assert driver.closed == 1
