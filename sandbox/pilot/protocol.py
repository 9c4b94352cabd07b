"""Study files: the protocol of a pilot with participants, validated into frozen dataclasses.

A study file (`studies/NAME.toml`, documented at the top of `studies/paper.toml`) names the
scene, the start order of the trials in every condition, the practice rounds, the robot
conditions with their settings, the questionnaires and the counterbalancing. `load_study`
refuses unknown keys, wrong types, unknown robots, scenes, starts and questionnaires with a
`StudyError` naming the file, the key and what was expected.

Counterbalancing. With `scheme = "permutations"` the n conditions are ordered by the n!
permutations of their order in the file, in lexicographic order (`itertools.permutations`);
participant k gets permutation k mod n!, where k is the number the participant ID ends with
(`P07` → k = 7). Any n! consecutive participant numbers therefore meet every order exactly
once (P01..P06 with three conditions get permutations 1, 2, 3, 4, 5, 0). With
`scheme = "fixed"` every participant meets `order`.

The counterbalancing and the trial seeds are the simulated study's (`sandbox.simstudy.study`
`condition_order`, `trial_seed`): trial t of every condition has the seed of
`SeedSequence([seed, k, t])` (common random numbers: each condition meets the same simulated
noise), so a pilot run with `--auto` is the simulated study's design. Practice rounds, the
questionnaire item orders (per participant and condition) and the `--auto` answers have seeds
of their own from `SeedSequence([seed, k, tag, ...])`. A session is therefore reproducible and
a resumed session continues with the same seeds.
"""

from __future__ import annotations

import hashlib
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from agents.config import ConfigError
from agents.registry import AGENTS, HUMANS, split_spec
from sandbox.analysis import StudyError
from sandbox.analysis.design import condition_order, derive_seed, trial_seed
from sandbox.pilot.questionnaires import QUESTIONNAIRES
from scenes.loader import SceneError, load_scene
from scenes.toml_table import MISSING, Table, did_you_mean, read_toml

STUDY_DIR = Path(__file__).resolve().parents[2] / "studies"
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


def study_path(name_or_path: str | Path) -> Path:
    """`paper` → `studies/paper.toml`; a path (with `/` or `.toml`) is used as is."""
    text = str(name_or_path)
    if text.endswith(".toml") or "/" in text or "\\" in text:
        return Path(text)
    return STUDY_DIR / f"{text}.toml"


def study_names() -> list[str]:
    """Names of the study files shipped in `studies/`."""
    return sorted(p.stem for p in STUDY_DIR.glob("*.toml"))


def load_study(name_or_path: str | Path) -> Study:
    """Read and validate a study file; raises `StudyError` (file: key: expected ...)."""
    path = study_path(name_or_path)
    if not path.is_file():
        known = ", ".join(study_names()) or "none"
        raise StudyError(str(path), "file", f"an existing study file or one of: {known}")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise StudyError(str(path), "file", "a study file in UTF-8 text") from None
    return parse_study(text, str(path), path.stem)


def parse_study(text: str, source: str, name: str) -> Study:
    """Validate the text of a study file into a `Study`; raises `StudyError`."""
    return _parse(read_toml(text, source, StudyError), source, name, text)


TOP_KEYS = (
    "description",
    "scene",
    "starts",
    "max_time",
    "seed",
    "questionnaires",
    "settings",
    "practice",
    "counterbalance",
    "auto",
    "conditions",
)


def _parse(data: dict[str, Any], source: str, name: str, text: str) -> Study:
    top = Table(source, data, "", TOP_KEYS, error=StudyError)
    description = top.text("description", "")
    scene_name = top.text("scene", "lab")
    try:
        scene = load_scene(scene_name)
    except SceneError as exc:
        raise top.fail("scene", f"a scene that loads ({exc})", scene_name) from None
    start_names = tuple(s.name for s in scene.starts)
    starts = top.names("starts", list(start_names), start_names)
    max_time = top.number("max_time", 60.0, unit="s", low="positive")
    seed = top.integer("seed", 0)
    quest = top.names("questionnaires", list(QUESTIONNAIRES), tuple(QUESTIONNAIRES), empty=True)
    settings = top.settings("settings")
    conditions = _conditions(top)
    ids = tuple(c.id for c in conditions)
    pr = top.table("practice", ("rounds", "robot", "starts"), {})
    practice = Practice(
        pr.integer("rounds", 3),
        _spec(pr, "robot", AGENTS, "robot", "teleop"),
        pr.names("starts", list(starts), start_names),
    )
    cb = top.table("counterbalance", ("scheme", "order"), {})
    scheme = cb.text("scheme", "permutations")
    if scheme not in SCHEMES:
        raise cb.fail(
            "scheme", f"one of {', '.join(SCHEMES)}", scheme, did_you_mean(scheme, SCHEMES)
        )
    order = cb.names("order", list(ids), ids)
    if sorted(order) != sorted(ids):
        raise cb.fail("order", f"every condition exactly once, a permutation of {list(ids)}", order)
    au = top.table("auto", ("human", "practice_robot"), {})
    auto = AutoConfig(
        _spec(au, "human", HUMANS, "simulated person", _default_auto_human()),
        _spec(au, "practice_robot", AGENTS, "robot", practice.robot),
    )
    return Study(
        name,
        source,
        description,
        scene_name,
        starts,
        max_time,
        seed,
        conditions,
        practice,
        scheme,
        order,
        quest,
        settings,
        auto,
        text,
    )


def _spec(t: Table, name: str, table: dict[str, str], what: str, default: Any = MISSING) -> str:
    """A robot or person spec whose name is registered in `table`."""
    v = t.text(name, default)
    known = sorted(table)
    if split_spec(v)[0] not in table:
        hint = did_you_mean(split_spec(v)[0], known)
        raise t.fail(name, f"a {what} name, one of {', '.join(known)}", v, hint)
    return v


def _default_auto_human() -> str:
    return "population" if "population" in HUMANS else "committed:random"


def _conditions(top: Table) -> tuple[Condition, ...]:
    if "conditions" not in top.value:
        raise top.fail("conditions", "[conditions.ID] tables, one per robot condition")
    ct = top.table("conditions", None)
    out = []
    for cid in ct.value:
        if not re.fullmatch(r"[A-Za-z0-9_-]{1,32}", cid):
            raise ct.fail(cid, "a condition id of 1-32 letters, digits, '-' and '_'")
        c = ct.table(cid, ("label", "robot", "settings"))
        label, robot = c.text("label", cid), _spec(c, "robot", AGENTS, "robot")
        out.append(Condition(cid, label, robot, c.settings("settings")))
    if not out:
        raise top.fail("conditions", "at least one [conditions.ID] table")
    if math.factorial(len(out)) > 720:
        raise top.fail("conditions", "at most 6 conditions (counterbalancing over n!)", len(out))
    return tuple(out)


def check_settings(study: Study) -> None:
    """Build every condition's controller and config with its settings, and start each
    controller in the study's scene, so that a bad setting or a controller that refuses the
    scene fails before a participant starts; raises `StudyError` naming the key."""

    from agents.registry import check_sections, check_values, make_agent
    from scenes.loader import load_scene

    scene = load_scene(study.scene)
    start = study.starts[0] if study.starts else scene.start_names[0]
    for cond in (None, *(c.id for c in study.conditions)):
        ov = study.overrides_for(cond)
        where = "settings" if cond is None else f"conditions.{cond}.settings"
        try:
            check_sections(ov, source=f"{study.source}: {where}")
            check_values(ov)
            agent = make_agent(study.condition(cond).robot, ov) if cond is not None else None
        except StudyError:
            raise
        except ConfigError as exc:
            if str(exc).startswith(study.source):
                raise StudyError.saying(study.source, where, str(exc).split(": ", 2)[-1]) from None
            key, _, detail = str(exc).partition(": ")
            raise StudyError.saying(study.source, f"{where}.{key}", detail) from None
        try:
            if agent is not None:
                agent.reset(scene, start, np.random.default_rng(0))
        except ConfigError as exc:  # the controller refuses this scene
            key = f"conditions.{cond}.robot"
            raise StudyError.saying(study.source, key, str(exc)) from None
