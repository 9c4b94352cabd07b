"""Study files: `studies/NAME.toml` (documented at the top of `studies/paper.toml`) read and
validated into the `Study` of `sandbox.pilot.protocol`.

A study file names the scene, the start order of the trials in every condition, the practice
rounds, the robot conditions with their settings, the questionnaires and the counterbalancing.
`load_study` refuses unknown keys, wrong types, unknown robots, scenes, starts and
questionnaires with a `StudyError` naming the file, the key and what was expected (through the
shared table reader), and `check_settings` builds every condition's settings and controller
before a participant starts.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import numpy as np

from agents.config import ConfigError
from agents.registry import AGENTS, HUMANS, split_spec
from sandbox.analysis import StudyError
from sandbox.pilot.protocol import SCHEMES, AutoConfig, Condition, Practice, Study
from sandbox.pilot.questionnaires import QUESTIONNAIRES
from scenes.loader import SceneError, load_scene
from scenes.toml_table import MISSING, Table, did_you_mean, read_toml

STUDY_DIR = Path(__file__).resolve().parents[2] / "studies"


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
        except ConfigError as exc:
            if str(exc).startswith(study.source):
                raise StudyError.saying(study.source, where, str(exc).split(": ", 2)[-1]) from None
            key, _, detail = str(exc).partition(": ")
            raise StudyError.saying(study.source, f"{where}.{key}", detail) from None
        if cond is None:
            continue
        try:  # the controller cannot be built (a checkpoint) or refuses this scene
            agent = make_agent(study.condition(cond).robot, ov)
            agent.reset(scene, start, np.random.default_rng(0))
        except ConfigError as exc:
            raise StudyError.saying(study.source, f"conditions.{cond}.robot", str(exc)) from None
