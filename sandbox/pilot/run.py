"""Running a participant's protocol: trials through `build_trial`, answers into the session.

The window (`sandbox/ui/pilot.py`) and `--auto` share these functions, so a pilot's trials are
configured, seeded and recorded the same way whoever takes part. A trial attempt is written to
the session as `running` once its run directory exists and closed as `done`, `aborted`,
`repeated` or `interrupted` when it ends; an exception marks it `interrupted` (with the error)
before it propagates.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np

from agents.protocols import Agent, HumanInput
from agents.runner import EpisodeRunner
from agents.spec import TrialSpec
from sandbox.pilot.protocol import Step
from sandbox.pilot.questionnaires import simulated_answers
from sandbox.pilot.session import Session
from sandbox.trial import build_trial

Say = Callable[[str], None]


def trial_spec(session: Session, step: Step, human: str) -> TrialSpec:
    """The `TrialSpec` of the next attempt of a trial step (`human` names the person)."""
    study = session.study
    return TrialSpec(
        scene=study.scene,
        start=step.start,
        robot=step.robot,
        human=human,
        seed=step.seed,
        max_time=study.max_time,
        out=str(session.runs),
        overrides=study.overrides_for(step.condition),
        name=session.run_name(step),
    )


def start_trial(
    session: Session,
    step: Step,
    *,
    human_spec: str,
    human: HumanInput | None = None,
    agent: Agent | None = None,
    robot: str | None = None,
) -> tuple[EpisodeRunner, dict[str, Any]]:
    """Build, reset and register one attempt; returns the runner and its session record.

    `robot` replaces the step's controller spec (`--auto` practice without an operator);
    `human`/`agent` are ready-made objects (the window's person, the teleop robot). The run's
    meta.json gets a `pilot` entry (study, participant, condition, step, attempt).
    """
    spec = trial_spec(session, step, human_spec)
    if robot is not None:
        spec = replace(spec, robot=robot)
    runner = build_trial(spec, human=human, agent=agent)
    cond = session.study.condition(step.condition) if step.condition else None
    runner.meta["pilot"] = {
        "study": session.study.name,
        "participant": session.data["participant"],
        "phase": step.phase,
        "condition": step.condition,
        "label": cond.label if cond else "practice",
        "block": step.block,
        "trial": step.trial,
        "step": step.index,
        "attempt": len(session.attempts(step)) + 1,
    }
    runner.reset()
    path = getattr(runner.recorder, "path", None)
    return runner, session.begin_trial(step, path, robot=spec.robot)


def finish_trial(session: Session, runner: EpisodeRunner, attempt: dict[str, Any]) -> None:
    """Close a trial the world ended (goal, collision, timeout, ...) as `done`."""
    runner.driver.close()
    session.end_trial(attempt, "done", runner.outcome)


def stop_trial(
    session: Session,
    runner: EpisodeRunner,
    attempt: dict[str, Any],
    status: str,
    reason: str,
    kind: str = "aborted",
) -> None:
    """End a running trial now as `aborted`, `repeated` or `interrupted`, with the reason;
    the recording ends with outcome `kind` ("aborted", or "error" after an exception)."""
    runner.abort(kind, f"{status}: {reason}")
    runner.driver.close()
    session.end_trial(attempt, status, runner.outcome, reason)


def run_to_end(session: Session, runner: EpisodeRunner, attempt: dict[str, Any]) -> None:
    """Step a trial headless until the world ends it; an exception interrupts it."""
    try:
        while not runner.done:
            runner.step()
    except BaseException as exc:
        reason = f"{type(exc).__name__}: {exc}"
        stop_trial(session, runner, attempt, "interrupted", reason, kind="error")
        raise
    finish_trial(session, runner, attempt)


def auto_human(session: Session) -> str:
    """The simulated person of `--auto` (the study's `[auto] human`); `population` becomes
    `population:k`, participant k's draw from the population, as in the simulated study."""
    spec = session.study.auto.human
    return f"population:{session.k}" if spec == "population" else spec


def run_auto(session: Session, say: Say = print) -> None:
    """The whole remaining protocol with a simulated participant and seeded random answers."""
    study = session.study
    human = auto_human(session)
    while (step := session.next_step()) is not None:
        if step.kind == "trial":
            robot = study.auto.practice_robot if step.phase == "practice" else None
            runner, attempt = start_trial(session, step, human_spec=human, robot=robot)
            run_to_end(session, runner, attempt)
            o = runner.outcome
            assert o is not None
            what = _what(session, step, attempt)
            say(f"  step {step.index:2d} {what:28s} {o.kind:13s} {o.t:6.2f} s")
            if step.phase == "main" and step.trial == len(study.starts) - 1:
                ok, n = session.successes(step.block)
                say(f"  condition {step.condition}: {ok} of {n} trials succeeded")
        else:
            answer_all(session, step)
            say(f"  step {step.index:2d} {_what(session, step):28s} answered")
    session.finish()


def answer_all(session: Session, step: Step) -> None:
    """Fill a questionnaire step's unanswered items with seeded random answers (`--auto`)."""
    assert step.condition is not None
    q = session.questionnaire(step)
    rng = np.random.default_rng(session.study.answer_seed(session.k, step.condition))
    answers = simulated_answers(q["order"], rng)
    for item_id in q["order"]:
        if item_id not in q["answers"]:
            session.answer(step, item_id, answers[item_id])


def _what(session: Session, step: Step, attempt: dict[str, Any] | None = None) -> str:
    if step.kind == "questionnaire":
        return f"questionnaire {step.condition}"
    if step.phase == "practice":
        robot = attempt["robot"] if attempt else step.robot
        return f"practice {step.trial + 1} {step.start} ({robot})"
    return f"{step.condition} {step.trial + 1} {step.start}"
