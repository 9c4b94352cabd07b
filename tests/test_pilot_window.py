"""The pilot window driven by synthetic events: trials, experimenter keys, questionnaire, quit."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pygame
import pytest

from sandbox.pilot.session import Session
from sandbox.pilot.study_file import parse_study

STUDY = """
max_time = 1.5
[practice]
rounds = 1
robot = "teleop"
[conditions.a]
label = "A"
robot = "stop"
[conditions.b]
label = "B"
robot = "straight"
"""


def key(k: int, text: str = "") -> list[pygame.event.Event]:
    events = [pygame.event.Event(pygame.KEYDOWN, key=k, mod=0, unicode=text)]
    if text:
        events.append(pygame.event.Event(pygame.TEXTINPUT, text=text))
    return events


@pytest.fixture
def app(tmp_path: Path):  # type: ignore[no-untyped-def]
    from sandbox.ui.pilot import PilotApp

    pygame.init()
    surf = pygame.display.set_mode((800, 600))
    session = Session.create(tmp_path, parse_study(STUDY, "w.toml", "w"), "P02", auto=False)
    a = PilotApp(session, surf)
    yield a
    if not a.closed:  # a test that leaves a trial running: end it as the window's quit does
        a.quit("the test ended")
    pygame.quit()


def send(app, *events: list[pygame.event.Event]) -> None:  # type: ignore[no-untyped-def]
    for group in events:
        for e in group:
            app.handle(e)


def frames(app, n: int) -> None:  # type: ignore[no-untyped-def]
    for _ in range(n):
        app.update()
        app.draw()


def test_practice_is_teleoperated_and_the_person_walks(app) -> None:  # type: ignore[no-untyped-def]
    assert app.state == "start"
    send(app, key(pygame.K_SPACE))
    assert app.state == "trial"
    frames(app, 1)
    y0 = app.runner.last_tick.obs.tf_map_human[1]
    send(app, key(pygame.K_i), key(pygame.K_s))  # robot forward (teleop), person walks -y
    frames(app, 45)
    tick = app.runner.last_tick
    assert tick.obs.tf_map_human[1] < y0 - 0.05
    assert abs(tick.robot_cmd.v) > 0.05  # the experimenter drives the robot
    pixels = pygame.surfarray.array3d(app.surface)
    assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 10  # the world, not a blank screen


def test_experimenter_keys_repeat_pause_abort_and_the_questionnaire(app) -> None:  # type: ignore[no-untyped-def]
    s = app.session
    send(app, key(pygame.K_SPACE))
    frames(app, 100)  # the practice trial times out
    assert app.state == "start" and s.data["trials"][0]["status"] == "done"
    send(app, key(pygame.K_r))  # repeat the trial just finished, with a typed reason
    assert app.state == "reason"
    send(app, key(pygame.K_6, "6"), *[key(ord(c), c) for c in "tripped"], key(pygame.K_RETURN))
    assert s.data["trials"][0]["status"] == "repeated"
    assert s.data["trials"][0]["reason"] == "other: tripped"
    assert app.state == "start" and app.step.phase == "practice"
    send(app, key(pygame.K_SPACE))
    frames(app, 5)
    send(app, key(pygame.K_p))
    t_paused = app.runner.last_tick.t
    frames(app, 10)
    assert app.runner.last_tick.t == t_paused  # paused: the world waits
    send(app, key(pygame.K_p))
    frames(app, 2)
    assert app.runner.last_tick.t > t_paused
    send(app, key(pygame.K_x), key(pygame.K_5, "5"))  # abort: the robot stopped for safety
    assert s.data["trials"][1]["status"] == "aborted"
    assert s.data["trials"][1]["reason"] == "experimenter stopped the robot for safety"
    kinds = [e["kind"] for e in s.data["events"]]
    assert "pause" in kinds and "resume" in kinds
    for _ in range(3):  # the first condition's three trials
        assert app.state == "start"
        send(app, key(pygame.K_SPACE))
        frames(app, 100)
    assert app.state == "successes"
    ok, n = s.successes(0)
    assert n == 3
    send(app, [pygame.event.Event(pygame.JOYBUTTONDOWN, instance_id=0, joy=0, button=0)])
    assert app.state == "questionnaire"
    quest = app.quest
    while app.state == "questionnaire":  # answer everything with the mouse
        app.draw()
        value, rect = quest.layout(app.surface.get_size())[1]
        send(app, [pygame.event.Event(pygame.MOUSEBUTTONDOWN, pos=rect.center, button=1)])
    q = json.loads(s.path.read_text())["questionnaires"][0]
    assert q["completed"] and {a["value"] for a in q["answers"].values()} == {2}
    assert app.state == "start" and app.step.block == 1


def test_quit_mid_trial_keeps_it_as_interrupted_and_resume_continues(app, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    from sandbox.ui.pilot import PilotApp

    send(app, key(pygame.K_SPACE))
    frames(app, 100)
    send(app, key(pygame.K_SPACE))
    frames(app, 10)
    send(app, key(pygame.K_ESCAPE))
    assert app.state == "confirm_quit"
    send(app, key(pygame.K_n))  # anything but Y: carry on
    assert app.state == "trial"
    send(app, key(pygame.K_ESCAPE), key(pygame.K_y))
    assert app.closed
    s = app.session
    assert s.data["status"] == "stopped"
    assert [t["status"] for t in s.data["trials"]] == ["done", "interrupted"]
    resumed = Session.resume(tmp_path, "w", "P02")
    again = PilotApp(resumed, app.surface)
    assert again.state == "start" and again.step.index == 1
