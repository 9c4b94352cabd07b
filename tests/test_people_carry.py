"""People carry like people: they keep the stick off the box, give way to a robot that will not,
lean to their nearer side, and their helmet walks as a head does (what motion capture reports)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from agents.humans.committed import CommittedHuman
from agents.humans.foresight import guard_stick, side_lean
from agents.humans.gait import GaitConfig, HeadMotion
from agents.humans.passing import Pass
from agents.humans.walking import CommittedConfig
from sandbox.analysis.signals import mean_acceleration
from scenes.loader import load_scene
from tests.test_humans import Scripted, run

BOX = ((0.425, -0.075), (0.575, -0.075), (0.575, 0.075), (0.425, 0.075))  # the lab's box


def box_pass() -> Pass:
    """The lab's box as a person passing it on the RIGHT sees it (the goal at -y)."""
    return Pass(0.5, 0.0, math.hypot(0.075, 0.075), 0.55, 0.0, -1.0, -1.0, 0.0, -1.0, BOX)


def min_stick_gap(ticks) -> float:  # type: ignore[no-untyped-def]
    p = box_pass()
    return min(p.segment_gap(*k.truth["stick_ends"]) for k in ticks)


# -- keeping the stick off the box -------------------------------------------------------------
def test_the_guard_departs_from_a_walk_that_carries_the_stick_into_the_box() -> None:
    # the robot's end 0.35 m behind the box and to its left, coming on at 0.2 m/s; the
    # person's end to the right: walking on at the robot's pace sweeps the stick into the box
    cfg = CommittedConfig(look_ahead=2.0)
    wrist = (0.85, 0.35, 0.0, -0.2)
    vx, vy, changed = guard_stick(cfg, [box_pass()], wrist, -0.05, 0.35, 0.0, -0.2, 0.2)
    assert changed and vy > -0.2 + 1e-9  # they hold back, or swing their end round behind
    # far from the box the same walk is left alone
    far = (0.85, 3.0, 0.0, -0.2)
    assert guard_stick(cfg, [box_pass()], far, -0.05, 3.0, 0.0, -0.2, 0.2) == (0.0, -0.2, False)


def test_a_person_who_sees_the_stick_coming_keeps_it_off_the_box() -> None:
    # side by side, a robot driving straight on past the box's left; the person set on the
    # right and never giving way: without looking ahead the stick runs into the box, with it
    # they hold back and swing their end round behind the robot, and the stick stays clear
    def person(look_ahead: float) -> CommittedHuman:
        walk = CommittedConfig(look_ahead=look_ahead, give_way=math.inf)
        return CommittedHuman("right", walk, lead_over=False)

    blind = run(person(0.0), Scripted(0.2), start="side", seconds=20.0)
    assert blind[-1].outcome is not None and blind[-1].outcome.kind == "collision"
    assert "stick touched obstacles[0]" in blind[-1].outcome.cause
    seeing = run(person(1.5), Scripted(0.2), start="side", seconds=20.0)
    assert all(k.outcome is None or k.outcome.kind != "collision" for k in seeing)
    assert min_stick_gap(seeing) > 0.02
    past = [k for k in seeing if k.truth["stick_ends"][1] < -0.3]  # the robot's end is past it
    start_x = seeing[0].truth["stick_ends"][2]
    assert past and past[0].truth["stick_ends"][2] > start_x + 0.3  # swung round toward +x


def test_a_person_takes_the_side_of_a_robot_that_will_not_give_way() -> None:
    walk = CommittedConfig(give_way=1.0)
    person = CommittedHuman("right", walk)
    ticks = run(person, Scripted(0.2), start="side", seconds=20.0)
    assert person.chosen == "left" and person.yielding is not None
    assert person.yielding.gave_way == 1
    assert all(k.outcome is None or k.outcome.kind != "collision" for k in ticks)
    # a robot headed past the box on their side keeps them on it
    keeps = CommittedHuman("left", walk)
    run(keeps, Scripted(0.2), start="behind", seconds=4.0)
    assert keeps.chosen == "left" and keeps.yielding is not None and keeps.yielding.gave_way == 0


def test_people_lean_to_the_side_their_end_starts_on() -> None:
    lab = load_scene("lab")
    assert side_lean(lab, "side", 3.0) == pytest.approx(-3.0 * 0.457, abs=0.01)  # end 0.46 m right
    assert side_lean(lab, "front", 3.0) > 0.0 and side_lean(lab, "behind", 3.0) > 0.0
    assert side_lean(lab, "side", 0.0) == 0.0
    person = CommittedHuman("random", CommittedConfig(side_lean=3.0))
    rng = np.random.default_rng(4)
    sides = []
    for _ in range(300):
        person.reset(lab, "side", rng)
        sides.append(person.chosen)
    p_left = 1.0 / (1.0 + math.exp(3.0 * 0.457))  # 0.20
    assert abs(sides.count("left") / 300 - p_left) < 0.07


# -- the helmet ---------------------------------------------------------------------------------
def walk_head(
    config: GaitConfig, speed: float, seconds: float = 30.0
) -> tuple[np.ndarray, np.ndarray]:
    """A body walking straight along -y at `speed`: (t (n,), helmet xy (n, 2)) at 60 Hz."""
    head = HeadMotion(config)
    t = np.arange(0.0, seconds, 1.0 / 60.0)
    xy = np.array([head.update(float(s), 0.0, -speed * s, 0.0, -speed)[:2] for s in t])
    return t, xy


def test_the_helmet_of_a_person_walking_steadily_moves_as_a_walking_head() -> None:
    # 0.7 m/s on open floor: the steps chain (no pause), one step per step_time, the head
    # sways `sway` to each side once a stride and surges fore and aft once a step; the
    # centre of mass's 4-7 cm of mediolateral excursion at 0.7-1.6 m/s (Orendurff et al. 2004)
    # and a forward speed varying by 10-20 % within a step put the planar acceleration the
    # study's analysis computes at about 0.4-1.0 m/s²
    for cfg in (GaitConfig(), GaitConfig(step_time=0.75, sway=0.02, surge=0.1)):
        t, xy = walk_head(cfg, 0.7)
        assert 0.4 < mean_acceleration(t, xy) < 1.0
        lateral = xy[300:, 0]
        assert lateral.max() == pytest.approx(cfg.sway, abs=0.002)
        assert lateral.min() == pytest.approx(-cfg.sway, abs=0.002)
        speed = -np.diff(xy[300:, 1]) * 60.0
        assert speed.min() > 0.1  # never standing: continuous walking
        spectrum = np.abs(np.fft.rfft(speed - speed.mean()))
        f = np.fft.rfftfreq(len(speed), 1.0 / 60.0)
        assert f[np.argmax(spectrum)] == pytest.approx(1.0 / cfg.step_time, rel=0.05)
        assert np.max(np.abs(xy[:, 1] + 0.7 * t)) < cfg.step_length  # the head keeps up


def test_the_helmet_steps_and_pauses_beside_a_slow_robot() -> None:
    cfg = GaitConfig(step_time=0.8, step_length=0.35, follow=0.0)
    t, xy = walk_head(cfg, 0.15)
    speed = np.hypot(*np.diff(xy, axis=0).T) * 60.0
    standing = speed < 1e-6
    assert 0.3 < standing.mean() < 0.8  # pausing between steps
    steps = np.flatnonzero(np.diff(standing.astype(int)) == -1)  # pause -> step
    assert len(steps) > 10
    assert speed.max() > 2.5 * 0.15  # each step is quicker than the hands
    assert np.max(np.abs(xy[:, 1] + 0.15 * t)) < cfg.step_length
    assert 0.3 < mean_acceleration(t, xy) < 1.5  # 4 * 0.15 / 0.8 = 0.75 fore-aft alone
    # with the trunk leaning on after the hands, the head keeps `follow` of their speed
    # between steps, and the steps are smaller: less acceleration for the same walk
    leaning = GaitConfig(step_time=0.8, step_length=0.35, follow=0.5)
    t2, xy2 = walk_head(leaning, 0.15)
    speed2 = np.hypot(*np.diff(xy2, axis=0).T) * 60.0
    assert np.mean(np.abs(speed2 - 0.5 * 0.15) < 1e-6) > 0.3  # between steps: half the pace
    assert mean_acceleration(t2, xy2) < 0.8 * mean_acceleration(t, xy)
    off = HeadMotion(GaitConfig(enabled=False))
    assert off.update(1.0, 0.3, -0.2, 0.1, 0.0) == (0.3, -0.2, 0.1, 0.0)


def test_motion_capture_reports_the_helmet_and_the_person_reads_their_body() -> None:
    seen = []

    class Watching(CommittedHuman):
        def read(self, obs):  # type: ignore[no-untyped-def]
            seen.append(obs.tf_map_human)
            return super().read(obs)

    ticks = run(Watching("left"), Scripted(0.2), start="behind", seconds=8.0)
    body = np.array([k.truth["human"][:2] for k in ticks])
    helmet = np.array([k.obs.tf_map_human[:2] for k in ticks])
    gap = np.hypot(*(helmet - body).T)
    assert gap.max() > 0.02 and gap.max() < GaitConfig().step_length  # apart, not far apart
    assert np.allclose(np.array(seen)[: len(body) - 1, :2], body[:-1])  # the person's own view
    v = np.array([k.obs.v_map_human for k in ticks])
    fd = np.diff(helmet, axis=0) * 60.0
    assert np.median(np.hypot(*(fd - 0.5 * (v[1:] + v[:-1])).T)) < 0.02  # its velocity
