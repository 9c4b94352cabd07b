"""The row of one trial, as batches, simulated studies and pilot analyses pass it around.

A `TrialRow` is JSON-ready (it goes into `summary.json` as is, but for `series`). Batches fill
what ran (`run_job`), the analysis of a recording fills `metrics`, `person` and `series`
(`sandbox.simstudy.batch.analyse`), a study or a pilot adds who and which condition.
"""

from __future__ import annotations

from typing import Any, TypedDict

__all__ = ["Series", "TrialRow"]


class Series(TypedDict):
    """What the study figures draw of one trial.

    Attributes:
        stick_xy: the stick centre's path at 10 Hz, `(n, 2)` as lists, m, map frame.
        entropy_binned: the belief's entropy in 0.1 s bins over the first 20 s, bit (None
            where the trial had ended or nothing was planned).
    """

    stick_xy: list[list[float]]
    entropy_binned: list[float | None]


class TrialRow(TypedDict, total=False):
    """One trial.

    Attributes:
        key: the trial's name in its batch or study. seed: its episode seed.
        outcome, cause, success: how it ended (`agents.types.Outcome`); outcome "error" with
            the exception as the cause when the trial could not run.
        completion_time_s: s, for a success; None otherwise. sim_time_s: simulated s.
        ticks: driver ticks. wall_time_s: s this machine took. recording: its run directory.
        metrics: `sandbox.analysis.metrics.trial_metrics` of the recording.
        person: who the person was (spec; kind and gait for a population participant).
        series: the figures' series.
        participant: the participant index k. robot: the condition (a robot spec in a
            simulated study, the condition's label in a pilot). start: the start name.
        position: 0-based index of the trial in the participant's session. human: the
            person spec. order: the participant's condition order.
        participant_id, step, condition, status, reason, block, trial: a pilot's session
            entries for the attempt.
    """

    key: str
    seed: int
    outcome: str
    cause: str
    success: bool
    completion_time_s: float | None
    sim_time_s: float
    ticks: int
    wall_time_s: float
    recording: str | None
    metrics: dict[str, Any]
    person: dict[str, Any]
    series: Series
    participant: int
    robot: str
    start: str
    position: int
    human: str
    order: list[str]
    participant_id: str
    step: int
    condition: str
    status: str
    reason: str | None
    block: int
    trial: int
