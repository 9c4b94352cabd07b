"""The protocol of a pilot with participants, as frozen dataclasses: the study (`Study`), its
conditions, practice rounds and steps, and who meets what in which order. Study files are read
into it by `sandbox.pilot.study_file`.

Counterbalancing. With `scheme = "permutations"` the n conditions are ordered by the n!
permutations of their order in the file, in lexicographic order (`itertools.permutations`);
participant k gets permutation k mod n!, where k is the number the participant ID ends with
(`P07` → k = 7). Any n! consecutive participant numbers therefore meet every order exactly
once (P01..P06 with three conditions get permutations 1, 2, 3, 4, 5, 0). With
`scheme = "fixed"` every participant meets `order`.

The counterbalancing and the trial seeds are the simulated study's ( `sandbox.analysis.design`:
`condition_order`, `trial_seed`): trial t of every condition has the seed of
`SeedSequence([seed, k, t])` (common random numbers: each condition meets the same simulated
noise), so a pilot run with `--auto` is the simulated study's design. Practice rounds, the
questionnaire item orders (per participant and condition) and the `--auto` answers have seeds of
their own from `SeedSequence([seed, k, tag, ...])`. A session is therefore reproducible and a
resumed session continues with the same seeds.
"""

from __future__ import annotations

import hashlib
import math
import re
from dataclasses import dataclass, field
from typing import Any

from sandbox.analysis import StudyError
from sandbox.analysis.design import condition_order, derive_seed, trial_seed

SCHEMES = ("permutations", "fixed")
_TAG_PRACTICE, _TAG_QUESTIONNAIRE, _TAG_ANSWERS = 3, 1, 2


@dataclass(frozen=True)
class Condition:
    """One robot condition.

    Attributes:
        id: the key of its table (`icmpc`), used in folder names and the session file.
        label: what reports print (`IC-MPC`); never shown to the participant.
        robot: controller spec for `agents.registry` (`icmpc`, `icmpc:paper`, `vanilla`).
        settings: `{section: {key: value}}` overrides, as `--set SECTION.KEY=VALUE`.
    """

    id: str
    label: str
    robot: str
    settings: dict[str, dict[str, Any]] = field(default_factory=dict)


@dataclass(frozen=True)
class Practice:
    """Familiarisation rounds before the conditions: `rounds` trials with `robot` from `starts`."""

    rounds: int
    robot: str
    starts: tuple[str, ...]


@dataclass(frozen=True)
class AutoConfig:
    """What `--auto` uses instead of a participant: a simulated person and a practice robot."""

    human: str
    practice_robot: str


@dataclass(frozen=True)
class Step:
    """One step of a participant's protocol.

    Attributes:
        index: position in the plan, from 0.
        kind: "trial" or "questionnaire".
        phase: "practice" or "main".
        condition: condition id (None for practice).
        block: position of the condition in this participant's order (-1 for practice).
        trial: trial number within the block or the practice, from 0.
        start: start configuration name ("" for a questionnaire).
        robot: controller spec ("" for a questionnaire).
        seed: the trial seed, or the seed of the questionnaire's item order.
    """

    index: int
    kind: str
    phase: str
    condition: str | None
    block: int
    trial: int
    start: str
    robot: str
    seed: int


@dataclass(frozen=True)
class Study:
    """A validated study file. `text` is the file as read (a session keeps a copy)."""

    name: str
    source: str
    description: str
    scene: str
    starts: tuple[str, ...]
    max_time: float
    seed: int
    conditions: tuple[Condition, ...]
    practice: Practice
    scheme: str
    order: tuple[str, ...]
    questionnaires: tuple[str, ...]
    settings: dict[str, dict[str, Any]]
    auto: AutoConfig
    text: str = ""

    @property
    def sha256(self) -> str:
        """Hash of the file text, recorded in every session."""
        return hashlib.sha256(self.text.encode("utf-8")).hexdigest()

    def condition(self, cid: str) -> Condition:
        """The condition with id `cid`."""
        return next(c for c in self.conditions if c.id == cid)

    def order_for(self, k: int) -> tuple[tuple[str, ...], int | None]:
        """Condition order of participant number `k`, and the permutation index (None: fixed)."""
        if self.scheme == "fixed":
            return self.order, None
        ids = tuple(c.id for c in self.conditions)
        index = k % math.factorial(len(ids))
        return condition_order(ids, k), index

    def overrides_for(self, condition: str | None) -> dict[str, dict[str, Any]]:
        """Study settings with the condition's settings on top (`{section: {key: value}}`)."""
        out = {s: dict(t) for s, t in self.settings.items()}
        if condition is not None:
            for section, table in self.condition(condition).settings.items():
                out.setdefault(section, {}).update(table)
        return out

    def plan(self, k: int) -> tuple[Step, ...]:
        """Every step of participant `k`: practice trials, then per condition its trials and
        the questionnaire."""
        steps: list[Step] = []
        for i in range(self.practice.rounds):
            start = self.practice.starts[i % len(self.practice.starts)]
            steps.append(
                Step(len(steps), "trial", "practice", None, -1, i, start, self.practice.robot, 0)
            )
        order, _ = self.order_for(k)
        for block, cid in enumerate(order):
            robot = self.condition(cid).robot
            for t, start in enumerate(self.starts):
                steps.append(Step(len(steps), "trial", "main", cid, block, t, start, robot, 0))
            if self.questionnaires:
                steps.append(Step(len(steps), "questionnaire", "main", cid, block, 0, "", "", 0))
        cindex = {c.id: i for i, c in enumerate(self.conditions)}
        return tuple(_with_seed(s, self.seed, k, cindex.get(s.condition or "", -1)) for s in steps)

    def answer_seed(self, k: int, condition: str) -> int:
        """Seed of the simulated answers of `--auto` for participant `k` in `condition`."""
        cindex = [c.id for c in self.conditions].index(condition)
        return derive_seed(self.seed, k, _TAG_ANSWERS, cindex)


def _with_seed(step: Step, seed: int, k: int, cindex: int) -> Step:
    from dataclasses import replace

    if step.kind == "questionnaire":  # per participant and condition, whatever the order
        return replace(step, seed=derive_seed(seed, k, _TAG_QUESTIONNAIRE, cindex))
    if step.phase == "practice":
        return replace(step, seed=derive_seed(seed, k, _TAG_PRACTICE, step.trial))
    return replace(step, seed=trial_seed(seed, k, step.trial))  # the same in every condition


def participant_number(participant: str) -> int:
    """The number a participant ID ends with (`P07` → 7); raises StudyError without one."""
    m = re.search(r"(\d+)$", participant)
    if not m:
        raise StudyError(
            "--participant",
            repr(participant),
            "an ID ending in a number (e.g. P07); the number picks the counterbalanced order",
        )
    return int(m.group(1))
