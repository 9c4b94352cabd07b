"""Simulated people behave as their docstrings say, in the real world with scripted robots."""

from __future__ import annotations

import math

import numpy as np
import pytest

from agents.config import ConfigError
from agents.humans.committed import CommittedHuman
from agents.humans.hesitant import HesitantConfig, HesitantPerson
from agents.humans.population import (
    Bases,
    PopulationConfig,
    PopulationPerson,
    draw,
    participant_rng,
)
from agents.humans.responsive import ResponsiveConfig, ResponsivePerson
from agents.humans.switcher import SwitcherConfig, SwitcherPerson
from agents.humans.walking import CommittedConfig
from agents.registry import UnknownNameError, make_human
from agents.spec import TrialSpec
from agents.types import Decision, RobotCommand
from sandbox.trial import build_trial


class Scripted:
    """A robot that drives at `v` and turns at `omega` until `turn_until` s, then straight."""

    name = "scripted"

    def __init__(self, v: float = 0.25, omega: float = 0.0, turn_until: float = 0.0) -> None:
        self.v, self.omega, self.turn_until = v, omega, turn_until

    def reset(self, scene, start, rng) -> None:  # type: ignore[no-untyped-def]
        pass

    def act(self, obs) -> Decision:  # type: ignore[no-untyped-def]
        w = self.omega if obs.t < self.turn_until else 0.0
        return Decision(RobotCommand(self.v, w))


def run(human, agent, start: str = "behind", seconds: float = 6.0, seed: int = 0):  # type: ignore[no-untyped-def]
    """Step a trial for `seconds` (or to its outcome); returns the ticks."""
    spec = TrialSpec(start=start, seed=seed, max_time=seconds, out=None)
    runner = build_trial(spec, agent=agent, human=human)
    runner.reset()
    ticks = []
    while not runner.done:
        ticks.append(runner.step())
    return ticks


def lateral_cmd(ticks, t0: float, t1: float) -> float:  # type: ignore[no-untyped-def]
    """Mean commanded velocity toward +x (LEFT in the lab) between t0 and t1."""
    v = [k.human_cmd.vx for k in ticks if t0 <= k.t < t1]
    return float(np.mean(v)) if v else math.nan


def test_responsive_is_led_to_the_side_the_robot_turns() -> None:
    for omega, side in ((0.8, "left"), (-0.8, "right")):
        person = ResponsivePerson(ResponsiveConfig(decide_distance=0.3))
        ticks = run(person, Scripted(0.1, omega, turn_until=2.5), seconds=5.0)
        assert person.side == side
        assert person.decided_at is not None
        assert person.config.reaction_delay < person.decided_at < 4.5
        p_side = person.p_left if side == "left" else 1.0 - person.p_left
        assert p_side >= person.config.threshold  # confident, not forced by the deadline
        undecided = [k for k in ticks if k.t < person.decided_at]
        assert all(k.human_cmd.vx == 0.0 for k in undecided)  # straight ahead until then


def test_responsive_goes_straight_while_undecided() -> None:
    person = ResponsivePerson(ResponsiveConfig(decide_distance=0.3))
    ticks = run(person, Scripted(0.15), seconds=3.0)
    undecided = [k for k in ticks if person.decided_at is None or k.t < person.decided_at]
    assert len(undecided) > 100
    assert max(abs(k.human_cmd.vx) for k in undecided) < 1e-9  # straight along -y
    assert min(k.human_cmd.vy for k in undecided[30:]) < -0.05  # and walking
    assert abs(person.p_left - 0.5) < 0.3


def test_responsive_commits_by_the_deadline_to_the_likelier_side() -> None:
    person = ResponsivePerson(ResponsiveConfig(gain=0.2, bias=0.3, decide_distance=1.2))
    run(person, Scripted(0.25), seconds=4.0)
    assert person.side == "left"  # its own lean: no cue from a robot driving straight
    assert person.decided_at is not None and person.p_left < 0.8


def test_committed_keeps_its_side_whatever_the_robot_does() -> None:
    person = CommittedHuman("left")
    ticks = run(person, Scripted(0.25, -0.6, turn_until=3.0), seconds=4.0)
    assert lateral_cmd(ticks, 0.5, 4.0) > 0.05


def test_committed_leads_the_stick_over_to_its_side() -> None:
    # side by side, the robot's end on the LEFT of the axis and a robot driving straight on:
    # the person committed to RIGHT (never giving way, the default) holds back and drags the
    # robot's end over to their side
    def wrist_x(k) -> float:  # type: ignore[no-untyped-def]
        return float(k.truth["stick_ends"][0])

    led = run(CommittedHuman("right"), Scripted(0.2), start="side", seconds=4.0)
    free = run(CommittedHuman("right", lead_over=False), Scripted(0.2), start="side", seconds=4.0)
    assert wrist_x(led[-1]) < wrist_x(led[0]) - 0.3  # the robot's end moved toward -x
    assert abs(wrist_x(free[-1]) - wrist_x(free[0])) < 0.1  # it holds its line otherwise
    assert lateral_cmd(led, 0.5, 4.0) < -0.2  # walking across toward their side
    # meanwhile they stay abreast of the robot's end instead of walking ahead toward the box
    body = [k.truth["human"] for k in (led[-1], free[-1])]
    assert body[0][1] > body[1][1] + 0.5
    assert abs(body[0][1] - led[-1].truth["stick_ends"][1]) < 0.3
    assert lateral_cmd(free, 0.5, 4.0) > -0.1


def test_switcher_switches_once() -> None:
    walk = CommittedConfig(give_way=math.inf)  # their own change of mind, no giving way
    person = SwitcherPerson(SwitcherConfig(first="left", switch_distance=1.2, walk=walk))
    ticks = run(person, Scripted(0.25), seconds=6.0)
    assert person.switched_at is not None and person.side == "right"
    t = person.switched_at
    assert lateral_cmd(ticks, 0.5, t) > 0.02
    assert lateral_cmd(ticks, t + 0.8, t + 3.0) < -0.02


def test_hesitant_pauses_and_steps_faster() -> None:
    inner = CommittedHuman("left")
    person = HesitantPerson(inner, HesitantConfig(step_time=0.6, pause_time=0.5))
    ticks = run(person, Scripted(0.25), seconds=6.0)
    speeds = np.array([math.hypot(k.human_cmd.vx, k.human_cmd.vy) for k in ticks])
    assert person.pauses >= 4
    stopped = speeds == 0.0
    assert 0.2 < stopped.mean() < 0.7
    starts = np.flatnonzero(np.diff(stopped.astype(int)) == 1)  # step -> pause transitions
    assert len(starts) >= 4
    steady = HesitantPerson(CommittedHuman("left"), HesitantConfig(walking_speed=0.1))
    ticks = run(steady, Scripted(0.25), seconds=3.0)
    assert all(k.human_cmd.vx or k.human_cmd.vy for k in ticks[60:-1] if k.obs.v_robot[0] >= 0.1)


def test_population_draws_are_seeded_and_varied() -> None:
    cfg = PopulationConfig(seed=7)
    a, b = PopulationPerson(cfg, 3), PopulationPerson(cfg, 3)
    assert a.participant == b.participant
    assert PopulationPerson(cfg, 4).participant != a.participant
    assert PopulationPerson(PopulationConfig(seed=8), 3).participant != a.participant
    people = [draw(cfg, participant_rng(cfg.seed, k), k) for k in range(400)]
    for block in range(0, 400, 10):  # quotas hold in every block of ten
        kinds = [p.kind for p in people[block : block + 10]]
        assert (kinds.count("responsive"), kinds.count("committed")) == (7, 2)
    assert len({tuple(p.kind for p in people[b : b + 10]) for b in range(0, 400, 10)}) > 10
    free = [draw(cfg, np.random.default_rng(k)) for k in range(400)]  # no index: drawn
    assert abs([p.kind for p in free].count("responsive") / 400 - 0.7) < 0.08
    for name, values in (
        ("speed", [p.walk.preferred_speed for p in people]),
        ("look_ahead", [p.walk.look_ahead for p in people]),
        ("give_way", [p.walk.give_way for p in people]),
        ("step_time", [p.gait.step_time for p in people]),
        ("sway", [p.gait.sway for p in people]),
    ):
        lo, hi = getattr(cfg, name)
        assert lo <= min(values) and max(values) <= hi and np.std(values) > 0.2 * (hi - lo)
    assert {p.walk.side_lean for p in people} == {cfg.lean}


def test_population_without_index_draws_at_each_reset() -> None:
    person = make_human("population")
    from scenes.loader import load_scene

    lab = load_scene("lab")
    person.reset(lab, "side", np.random.default_rng(1))
    first = person.participant
    person.reset(lab, "side", np.random.default_rng(2))
    assert person.participant != first


def test_bad_names_and_settings_are_user_errors() -> None:
    with pytest.raises(UnknownNameError, match="population:K"):
        make_human("population:x")
    with pytest.raises(UnknownNameError, match="switcher:left"):
        make_human("switcher:up")
    with pytest.raises(ConfigError, match="responsive.nope"):
        make_human("responsive", {"responsive": {"nope": "1"}})
    with pytest.raises(ConfigError, match="responsive"):
        make_human("responsive", {"responsive": {"threshold": "0.3"}})
    with pytest.raises(ConfigError, match="replay"):
        make_human("replay")
    assert make_human("hesitant:left").inner.name == "committed:left"


OVERRIDES = {
    "committed": {"clearance": "0.6", "insist_speed": "0.05"},
    "responsive": {"memory": "3.5"},
    "switcher": {"first": "left"},
    "gait": {"surge": "0.1"},
}


def test_population_people_take_the_non_drawn_settings() -> None:
    plain = [make_human(f"population:{k}").participant for k in range(20)]
    people = [make_human(f"population:{k}", OVERRIDES) for k in range(20)]
    kinds = {p.participant.kind for p in people}
    assert kinds == {"responsive", "committed", "switcher"}
    for person, before in zip(people, plain, strict=True):
        p = person.participant
        assert (p.walk.clearance, p.walk.insist_speed) == (0.6, 0.05)
        assert p.walk.preferred_speed == before.walk.preferred_speed  # drawn traits unchanged
        assert p.walk.max_accel == before.walk.max_accel
        if p.kind == "responsive":
            assert p.responsive.memory == 3.5 and p.responsive.walk.clearance == 0.6
            assert p.responsive.gain == before.responsive.gain
            assert person.person.config.memory == 3.5  # the built person runs on it
        if p.kind == "switcher":
            assert p.switcher.first == "left" and p.switcher.walk.clearance == 0.6
        assert p.gait.surge == 0.1 and p.gait.step_time == before.gait.step_time
        assert person.head is not None and person.head.config == p.gait  # their helmet
    free = make_human("population", OVERRIDES)  # drawn anew at each reset: same settings
    from scenes.loader import load_scene

    free.reset(load_scene("lab"), "side", np.random.default_rng(3))
    assert free.participant.walk.clearance == 0.6


@pytest.mark.parametrize(
    ("section", "key", "range_name"),
    [
        ("committed", "preferred_speed", "population.speed"),
        ("committed", "max_accel", "population.accel"),
        ("responsive", "gain", "population.gain"),
        ("responsive", "bias", "population.bias_sd"),
        ("switcher", "switch_distance", "population.switch"),
        ("committed", "look_ahead", "population.look_ahead"),
        ("committed", "give_way", "population.give_way"),
        ("committed", "side_lean", "population.lean"),
        ("gait", "step_time", "population.step_time"),
        ("gait", "sway", "population.sway"),
    ],
)
def test_population_refuses_overrides_of_drawn_traits(
    section: str, key: str, range_name: str
) -> None:
    for name in ("population", "population:2"):
        with pytest.raises(ConfigError, match=rf"{section}\.{key}: .*{range_name}"):
            make_human(name, {section: {key: "0.6"}})
    with pytest.raises(ConfigError, match="committed.nope"):  # unknown keys still name the key
        make_human("population:2", {"committed": {"nope": "1"}})


def test_population_draws_unchanged_without_overrides() -> None:
    cfg = PopulationConfig()
    for k in range(30):
        expected = draw(cfg, participant_rng(cfg.seed, k), k)
        assert make_human(f"population:{k}").participant == expected
        assert make_human(f"population:{k}", {}).participant == expected
    rng_a, rng_b = np.random.default_rng(5), np.random.default_rng(5)
    with_bases = [draw(cfg, rng_b, None, Bases()) for _ in range(10)]
    assert [draw(cfg, rng_a) for _ in range(10)] == with_bases
