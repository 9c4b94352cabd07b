"""Study files: the paper's protocol, counterbalancing, seeds, and clear errors for bad files."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import pytest

from sandbox.analysis import StudyError
from sandbox.pilot.protocol import participant_number
from sandbox.pilot.study_file import check_settings, load_study, parse_study

THREE = """
scene = "lab"
[conditions.icmpc]
robot = "icmpc"
[conditions.vanilla]
robot = "vanilla"
[conditions.halt]
robot = "stop"
"""


def test_paper_study_is_the_papers_design() -> None:
    study = load_study("paper")
    assert [c.id for c in study.conditions] == ["icmpc", "vanilla", "vrnn"]
    assert [c.label for c in study.conditions] == ["IC-MPC", "Vanilla-MPC", "VRNN"]
    orders = {study.order_for(k)[0] for k in range(1, 7)}  # P01..P06: every order once
    assert len(orders) == 6
    assert study.scene == "lab" and study.starts == ("side", "behind", "front")
    assert study.practice.rounds == 3 and study.practice.robot == "teleop"
    assert study.questionnaires == ("rosas", "fluency")
    assert study.scheme == "permutations"
    assert "checkpoint" in study.text  # what the VRNN condition needs is explained in the file
    two = load_study("paper2")
    assert [c.id for c in two.conditions] == ["icmpc", "vanilla"]
    plan = two.plan(7)
    kinds = [(s.phase, s.kind) for s in plan]
    assert (
        kinds
        == [("practice", "trial")] * 3 + ([("main", "trial")] * 3 + [("main", "questionnaire")]) * 2
    )
    assert [s.start for s in plan if s.phase == "main" and s.kind == "trial"] == [
        "side",
        "behind",
        "front",
    ] * 2


def test_participant_number_comes_from_the_end_of_the_id() -> None:
    assert participant_number("P07") == 7
    assert participant_number("pilot-2_12") == 12
    with pytest.raises(StudyError, match="ending in a number"):
        participant_number("alice")


def test_every_permutation_once_per_n_factorial_participants() -> None:
    study = parse_study(THREE, "three.toml", "three")
    ids = [c.id for c in study.conditions]
    all_orders = set(itertools.permutations(ids))
    n = math.factorial(3)
    for first in (0, 1, 5, 13):  # any n! consecutive participant numbers
        orders = [study.order_for(k)[0] for k in range(first, first + n)]
        assert set(orders) == all_orders and len(orders) == n
    assert study.order_for(7) == (study.order_for(1)[0], 1)  # k mod n!
    # the order in the plan is the order the participant meets
    blocks = [s.condition for s in study.plan(4) if s.kind == "questionnaire"]
    assert tuple(blocks) == study.order_for(4)[0]


def test_fixed_order() -> None:
    text = THREE + '[counterbalance]\nscheme = "fixed"\norder = ["halt", "icmpc", "vanilla"]\n'
    study = parse_study(text, "f.toml", "f")
    assert {study.order_for(k)[0] for k in range(12)} == {("halt", "icmpc", "vanilla")}
    assert study.order_for(3)[1] is None


def test_seeds_common_across_conditions_and_questionnaire_order_per_condition() -> None:
    study = parse_study(THREE, "three.toml", "three")
    plan_a, plan_b = study.plan(2), study.plan(3)
    seeds = {}
    for s in plan_a:
        if s.kind == "trial" and s.phase == "main":
            seeds.setdefault(s.trial, set()).add(s.seed)
    assert all(len(v) == 1 for v in seeds.values())  # trial t: the same seed in every condition
    assert len({next(iter(v)) for v in seeds.values()}) == len(study.starts)
    qa = {s.condition: s.seed for s in plan_a if s.kind == "questionnaire"}
    qb = {s.condition: s.seed for s in plan_b if s.kind == "questionnaire"}
    assert len(set(qa.values())) == 3 and set(qa.values()).isdisjoint(qb.values())
    assert study.plan(2) == plan_a  # reproducible


BAD = [
    ("max_tme = 3\n" + THREE, "max_tme", "did you mean 'max_time'"),
    ("max_time = 'long'\n" + THREE, "max_time", "a positive finite number (s)"),
    ("seed = -1\n" + THREE, "seed", "non-negative integer"),
    ("[conditions.a]\nrobot = 'rrt'\n", "conditions.a.robot", "a robot name, one of"),
    ("[conditions.a]\nlabel = 'A'\n", "conditions.a.robot", "the key is missing"),
    ("[conditions.a]\nrobot = 'stop'\ncolour = 1\n", "conditions.a.colour", "known keys"),
    ("scene = 'moon'\n[conditions.a]\nrobot = 'stop'\n", "scene", "a scene that loads"),
    ("starts = ['side', 'left']\n" + THREE, "starts", "'left' is not one"),
    ("questionnaires = ['nasa-tlx']\n" + THREE, "questionnaires", "rosas"),
    ("scene = 'lab'\n", "conditions", "[conditions.ID] tables"),
    (THREE + "[practice]\nrounds = 1.5\n", "practice.rounds", "non-negative integer"),
    (THREE + "[counterbalance]\nscheme = 'latin'\n", "counterbalance.scheme", "permutations"),
    (
        THREE + "[counterbalance]\nscheme = 'fixed'\norder = ['icmpc', 'icmpc', 'halt']\n",
        "counterbalance.order",
        "every condition exactly once",
    ),
    (THREE + "[auto]\nhuman = 'robot'\n", "auto.human", "simulated person name"),
    ("scene = [\n", "end of document", "valid TOML"),
]


@pytest.mark.parametrize(("text", "key", "expected"), BAD)
def test_bad_study_files_name_the_file_the_key_and_the_expectation(
    tmp_path: Path, text: str, key: str, expected: str
) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(StudyError) as err:
        load_study(path)
    msg = str(err.value)
    assert msg.startswith(f"{path}: {key}: expected"), msg
    assert expected in msg


def test_bad_settings_fail_before_the_participant_starts(tmp_path: Path) -> None:
    text = THREE + "[conditions.icmpc.settings.icmpc]\nsamplez = 10\n"
    study = parse_study(text, "s.toml", "s")
    with pytest.raises(StudyError, match=r"s.toml: conditions.icmpc.settings.icmpc.samplez"):
        check_settings(study)
    ok = parse_study(THREE + "[conditions.icmpc.settings.icmpc]\nsamples = 50\n", "s.toml", "s")
    check_settings(ok)
    assert ok.overrides_for("icmpc") == {"icmpc": {"samples": 50}}
    assert ok.overrides_for("vanilla") == {}


def test_missing_study_lists_the_known_ones() -> None:
    with pytest.raises(StudyError, match="one of: .*paper"):
        load_study("no_such_study")
