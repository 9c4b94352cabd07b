"""Questionnaires: the published items and scales, scoring, alpha, and the screen's three inputs."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pygame
import pytest

from sandbox.pilot import questionnaires as qn


def test_rosas_items_and_scale_as_published() -> None:
    q = qn.QUESTIONNAIRES["rosas"]
    assert (q.low, q.high) == (1, 9)
    assert dict(q.anchors) == {
        1: "Definitely not associated",
        5: "Neutral",
        9: "Definitely associated",
    }
    words = {
        s: {qn.ITEMS[i].text for i in qn.SUBSCALES[s]}
        for s in ("warmth", "competence", "discomfort")
    }
    assert words == {
        "warmth": {"Feeling", "Happy", "Organic", "Compassionate", "Social", "Emotional"},
        "competence": {
            "Knowledgeable",
            "Interactive",
            "Responsive",
            "Capable",
            "Competent",
            "Reliable",
        },
        "discomfort": {"Aggressive", "Awful", "Scary", "Awkward", "Dangerous", "Strange"},
    }
    assert not any(i.reverse for i in q.items) and len(q.items) == 18


def test_fluency_items_and_reverse_scoring() -> None:
    q = qn.QUESTIONNAIRES["fluency"]
    assert (q.low, q.high) == (1, 7) and len(q.items) == 7
    reverse = {i.text for i in q.items if i.reverse}
    assert reverse == {"The robot was unintelligent.", "The robot was uncooperative."}
    assert "The human-robot team worked fluently together." in {i.text for i in q.items}
    assert qn.score("fluency.unintelligent", 2) == 6  # 8 - x
    assert qn.score("fluency.fluently", 2) == 2
    answers = {i.id: 7 for i in q.items}  # agreeing with everything, reverse items included
    assert qn.subscale_scores(answers)["fluency"] == pytest.approx((5 * 7 + 2 * 1) / 7)


def test_incomplete_subscale_is_missing_not_averaged() -> None:
    answers = {i: 5 for i in qn.SUBSCALES["warmth"][:-1]}
    assert qn.subscale_scores(answers)["warmth"] is None
    with pytest.raises(ValueError, match="rosas.happy: expected an integer 1..9"):
        qn.check_answer("rosas.happy", 10)
    with pytest.raises(ValueError):
        qn.check_answer("fluency.trustworthy", True)


def test_item_order_is_seeded_and_shuffles_within_each_questionnaire() -> None:
    a = qn.item_order(["rosas", "fluency"], 11)
    assert a == qn.item_order(["rosas", "fluency"], 11)
    assert a != qn.item_order(["rosas", "fluency"], 12)
    assert {i.split(".")[0] for i in a[:18]} == {"rosas"} and len(set(a)) == 25
    assert a[:18] != [i.id for i in qn.QUESTIONNAIRES["rosas"].items]
    assert [i.split(".")[0] for i in qn.item_order(["fluency", "rosas"], 1)][0] == "fluency"


def test_cronbach_alpha_matches_the_hand_computation() -> None:
    x = [[2, 3, 3], [4, 4, 5], [3, 5, 4], [5, 5, 6], [1, 2, 2]]
    k = 3

    def var(v: list[Fraction]) -> Fraction:
        m = sum(v) / len(v)
        return sum((a - m) ** 2 for a in v) / (len(v) - 1)

    cols = [[Fraction(r[j]) for r in x] for j in range(k)]
    totals = [Fraction(sum(r)) for r in x]
    hand = Fraction(k, k - 1) * (1 - sum(var(c) for c in cols) / var(totals))
    assert qn.cronbach_alpha(np.array(x)) == pytest.approx(float(hand), abs=1e-12)
    # by hand: item variances 2.5 + 1.7 + 2.5 = 6.7, total variance 18.7
    assert hand == Fraction(3, 2) * (1 - Fraction(67, 187)) == Fraction(180, 187)
    assert np.isnan(qn.cronbach_alpha(np.ones((4, 3))))  # no variance: undefined
    assert np.isnan(qn.cronbach_alpha(np.array(x)[:1]))


def test_simulated_answers_are_seeded_in_range_and_consistent() -> None:
    ids = qn.item_order(["rosas", "fluency"], 3)
    a = qn.simulated_answers(ids, np.random.default_rng(5))
    assert a == qn.simulated_answers(ids, np.random.default_rng(5))
    for i, v in a.items():
        qn.check_answer(i, v)
    rows = [qn.simulated_answers(ids, np.random.default_rng(s)) for s in range(40)]
    assert qn.cronbach_alpha(qn.item_matrix(rows, "fluency")) > 0.6


# --- the screen --------------------------------------------------------------------------------
@pytest.fixture
def screen():  # type: ignore[no-untyped-def]
    from sandbox.ui.questionnaire import QuestionnaireScreen

    pygame.init()
    surf = pygame.display.set_mode((900, 600))
    got: list[tuple[str, int]] = []
    ids = qn.item_order(["rosas", "fluency"], 4)
    s = QuestionnaireScreen(ids, {}, lambda i, v: got.append((i, v)))
    s.draw(surf)
    yield s, got, surf
    pygame.quit()


def key(k: int) -> pygame.event.Event:
    return pygame.event.Event(pygame.KEYDOWN, key=k, mod=0, unicode="")


def test_keyboard_digits_arrows_enter_and_backspace(screen) -> None:  # type: ignore[no-untyped-def]
    s, got, surf = screen
    first = s.item_id
    s.handle(key(pygame.K_7))
    assert got == [(first, 7)] and s.item_id != first
    second = s.item_id
    s.handle(key(pygame.K_RIGHT))
    s.handle(key(pygame.K_RIGHT))  # from the midpoint 5 to 7
    s.handle(key(pygame.K_RETURN))
    assert got[-1] == (second, 7)
    s.handle(key(pygame.K_BACKSPACE))  # back to change the second answer
    assert s.item_id == second and s.cursor == 7
    s.handle(key(pygame.K_2))
    assert got[-1] == (second, 2) and s.answers[second] == 2
    assert s.item_id not in (first, second)  # back to the first open item


def test_mouse_click_on_an_option(screen) -> None:  # type: ignore[no-untyped-def]
    s, got, surf = screen
    item = s.item_id
    value, rect = s.layout(surf.get_size())[2]  # the third option: 3
    s.handle(pygame.event.Event(pygame.MOUSEMOTION, pos=rect.center, rel=(0, 0), buttons=(0, 0, 0)))
    assert s.hover == value
    s.handle(pygame.event.Event(pygame.MOUSEBUTTONDOWN, pos=rect.center, button=1))
    assert got == [(item, 3)]
    s.handle(pygame.event.Event(pygame.MOUSEBUTTONDOWN, pos=(5, 5), button=1))  # not an option
    assert len(got) == 1


def test_gamepad_stick_hat_and_buttons(screen) -> None:  # type: ignore[no-untyped-def]
    s, got, surf = screen
    item = s.item_id

    def axis(v: float) -> None:
        s.handle(pygame.event.Event(pygame.JOYAXISMOTION, instance_id=0, joy=0, axis=0, value=v))

    axis(0.9)
    axis(0.95)  # still held: moves once
    axis(0.1)
    axis(-0.8)
    axis(0.0)
    axis(-0.8)  # 5 -> 6 -> 5 -> 4
    s.handle(pygame.event.Event(pygame.JOYHATMOTION, instance_id=0, joy=0, hat=0, value=(-1, 0)))
    s.handle(pygame.event.Event(pygame.JOYBUTTONDOWN, instance_id=0, joy=0, button=0))
    assert got == [(item, 3)]
    s.handle(pygame.event.Event(pygame.JOYBUTTONDOWN, instance_id=0, joy=0, button=1))
    assert s.item_id == item  # B: back


def test_the_screen_finishes_after_every_item(screen) -> None:  # type: ignore[no-untyped-def]
    s, got, surf = screen
    for _ in range(25):
        s.handle(key(pygame.K_4))
        s.draw(surf)
    assert s.done and len(got) == 25 and {i for i, _ in got} == set(qn.ITEMS)
    # 4 is a valid answer on both scales; 9 would not be on Fluency's
    assert all(v == 4 for _, v in got)
