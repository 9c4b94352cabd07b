"""The pilot window: a participant's session, screen by screen, with the experimenter's keys.

The participant sees a start screen before each trial, the world while a trial runs (no
overlays: nothing of what the robot believes), the number of successes after each condition,
then the questionnaires. They walk with W A S D / the arrows or the first gamepad's stick and
start a trial with Space or the A button.

Experimenter keys (F1 lists them on screen):
    P           pause / resume the trial (recorded)
    R           repeat: the running trial, or on a start screen the trial just finished;
                asks for a reason (1-6 from the list, or typed, Enter), recorded
    X           abort the running trial (a failed trial, not run again); asks for a reason
    Esc         quit; Y confirms: the running trial is marked interrupted, and
                `main.py pilot ... --resume` continues from it
    I J K L     drive the robot in the practice rounds (or the second gamepad)
"""

from __future__ import annotations

from typing import Any

import pygame

from agents.registry import make_agent
from sandbox.input import HubHuman, InputHub
from sandbox.pilot.protocol import Step
from sandbox.pilot.run import finish_trial, start_trial, stop_trial
from sandbox.pilot.session import Session
from sandbox.ui import pilot_screens as screens
from sandbox.ui.frames import FramePacer
from sandbox.ui.pilot_screens import REASONS
from sandbox.ui.questionnaire import QuestionnaireScreen
from sandbox.ui.render import Overlays, View, WorldRenderer
from sandbox.ui.theme import Fonts

FPS = 60
_GO_KEYS = (pygame.K_SPACE, pygame.K_RETURN, pygame.K_KP_ENTER)


class PilotApp:
    """The session's screens as a state machine driven by `handle(event)` and `update()`.

    States: start, trial, reason (choosing a repeat/abort reason), successes, questionnaire,
    confirm_quit, done. `closed` turns True when the window should close.
    """

    def __init__(self, session: Session, surface: pygame.Surface, hub: InputHub | None = None):
        self.session, self.surface = session, surface
        self.hub = hub or InputHub(bindings=())
        self.fonts = Fonts()
        self.renderer = WorldRenderer(self.fonts)
        self.view: View | None = None
        self.state, self.closed, self.help = "start", False, False
        self.paused = False
        self.runner: Any = None
        self.attempt: dict[str, Any] | None = None
        self.step: Step | None = None
        self.last_trial: Step | None = None
        self.shown_successes: set[int] = set()
        self.quest: QuestionnaireScreen | None = None
        self.reason_for: str = ""  # "repeat" or "abort"
        self.reason_text = ""
        self.back_to = "start"
        self._eat_text = ""  # the digit that chose a reason also arrives as TEXTINPUT
        self._advance()

    # --- protocol ---------------------------------------------------------------------------
    def _advance(self) -> None:
        """Go to the screen of the next unfinished step."""
        self.step = self.session.next_step()
        if self.step is None:
            if self.session.data["status"] != "complete":
                self.session.finish()
            self.state = "done"
        elif self.step.kind == "questionnaire" and self.step.block not in self.shown_successes:
            self.state = "successes"
        elif self.step.kind == "questionnaire":
            self._open_questionnaire(self.step)
        else:
            self.state = "start"

    def _open_questionnaire(self, step: Step) -> None:
        q = self.session.questionnaire(step)
        answers = {k: v["value"] for k, v in q["answers"].items()}
        self.quest = QuestionnaireScreen(
            q["order"], answers, lambda i, v: self.session.answer(step, i, v), self.fonts
        )
        self.state = "questionnaire"

    def _begin_trial(self) -> None:
        step = self.step
        assert step is not None and step.kind == "trial"
        study = self.session.study
        agent = make_agent(step.robot, study.overrides_for(step.condition))
        if hasattr(agent, "attach"):  # teleop: the experimenter's keys or the second pad
            agent.attach(self.hub.robot_command)
        self.runner, self.attempt = start_trial(
            self.session, step, human_spec="interactive", human=HubHuman(self.hub), agent=agent
        )
        self.attempt["input"] = self.hub.person_source  # keyboard or which gamepad
        self.session.save()
        if self.view is None or self.view.scene is not self.runner.scene:
            self.view = View(self.runner.scene, Overlays(False, False, None, False))
            w, h = self.surface.get_size()
            self.renderer.fit(self.runner.scene, (0, 0, w, h))
        self.paused, self.state = False, "trial"

    def _end_trial(self) -> None:
        assert self.runner is not None and self.attempt is not None and self.step is not None
        finish_trial(self.session, self.runner, self.attempt)
        self.last_trial, self.runner, self.attempt = self.step, None, None
        self._advance()

    def _stop(self, status: str, reason: str) -> None:
        """Abort, repeat or interrupt the running trial with a reason."""
        assert self.runner is not None and self.attempt is not None
        stop_trial(self.session, self.runner, self.attempt, status, reason)
        self.last_trial = self.step if status == "aborted" else self.last_trial
        self.runner, self.attempt = None, None
        self._advance()

    def _apply_reason(self, reason: str) -> None:
        if self.back_to == "trial" and self.runner is not None:
            self._stop("repeated" if self.reason_for == "repeat" else "aborted", reason)
        elif self.reason_for == "repeat" and self.last_trial is not None:
            self.session.repeat_last(self.last_trial, reason)
            self.shown_successes.discard(self.last_trial.block)
            self.last_trial = None
            self._advance()
        else:
            self.state = self.back_to

    # --- events -----------------------------------------------------------------------------
    def handle(self, event: pygame.event.Event) -> None:
        """React to one event (the hub sees every event for the walking state and pads)."""
        self.hub.handle(event)
        if event.type == pygame.QUIT:
            self.quit("window closed")
            return
        if event.type == pygame.KEYDOWN and event.key == pygame.K_F1:
            self.help = not self.help
            return
        handler = getattr(self, f"_on_{self.state}")
        handler(event)

    def _go(self, event: pygame.event.Event) -> bool:
        return (event.type == pygame.KEYDOWN and event.key in _GO_KEYS) or (
            event.type == pygame.JOYBUTTONDOWN and event.button == 0
        )

    def _key(self, event: pygame.event.Event, *keys: int) -> bool:
        return event.type == pygame.KEYDOWN and event.key in keys

    def _on_start(self, event: pygame.event.Event) -> None:
        if self._go(event):
            self._begin_trial()
        elif self._key(event, pygame.K_r) and self.last_trial is not None:
            self._ask_reason("repeat", "start")
        elif self._key(event, pygame.K_ESCAPE):
            self.back_to, self.state = self.state, "confirm_quit"

    def _on_trial(self, event: pygame.event.Event) -> None:
        if self._key(event, pygame.K_p):
            self.paused = not self.paused
            step = self.step.index if self.step is not None else None
            self.session.log("pause" if self.paused else "resume", step=step)
        elif self._key(event, pygame.K_r):
            self._ask_reason("repeat", "trial")
        elif self._key(event, pygame.K_x):
            self._ask_reason("abort", "trial")
        elif self._key(event, pygame.K_ESCAPE):
            self.back_to, self.state = "trial", "confirm_quit"

    def _on_successes(self, event: pygame.event.Event) -> None:
        if self._go(event):
            assert self.step is not None
            self.shown_successes.add(self.step.block)
            self._open_questionnaire(self.step)
        elif self._key(event, pygame.K_r) and self.last_trial is not None:
            self._ask_reason("repeat", "successes")
        elif self._key(event, pygame.K_ESCAPE):
            self.back_to, self.state = self.state, "confirm_quit"

    def _on_questionnaire(self, event: pygame.event.Event) -> None:
        if self._key(event, pygame.K_ESCAPE):
            self.back_to, self.state = self.state, "confirm_quit"
            return
        assert self.quest is not None
        self.quest.handle(event)
        if self.quest.done:
            self.quest = None
            self._advance()

    def _on_done(self, event: pygame.event.Event) -> None:
        if self._key(event, pygame.K_ESCAPE) or self._go(event):
            self.closed = True

    def _on_confirm_quit(self, event: pygame.event.Event) -> None:
        if self._key(event, pygame.K_y):
            self.quit("experimenter quit")
        elif event.type == pygame.KEYDOWN:
            self.state = self.back_to

    def _ask_reason(self, what: str, back_to: str) -> None:
        self.reason_for, self.back_to, self.reason_text, self._eat_text = what, back_to, "", ""
        self.state = "reason"
        pygame.key.start_text_input()

    def _on_reason(self, event: pygame.event.Event) -> None:
        if event.type == pygame.TEXTINPUT:
            if event.text == self._eat_text:
                self._eat_text = ""
            elif not (self.reason_text == "" and event.text.isdigit()):
                self.reason_text += event.text
        elif event.type != pygame.KEYDOWN:
            return
        elif event.key == pygame.K_ESCAPE:
            pygame.key.stop_text_input()
            self.state = self.back_to
        elif event.key == pygame.K_BACKSPACE:
            self.reason_text = self.reason_text[:-1]
        elif event.key in (pygame.K_RETURN, pygame.K_KP_ENTER) and self.reason_text.strip():
            pygame.key.stop_text_input()
            self._apply_reason(self.reason_text.strip())
        elif self.reason_text == "" and pygame.K_1 <= event.key < pygame.K_1 + len(REASONS):
            choice = REASONS[event.key - pygame.K_1]
            self._eat_text = str(event.key - pygame.K_0)
            if choice == "other":
                self.reason_text = "other: "
            else:
                pygame.key.stop_text_input()
                self._apply_reason(choice)

    def quit(self, reason: str) -> None:
        """End the session now; a running trial is kept and marked interrupted."""
        if self.runner is not None and self.attempt is not None:
            stop_trial(self.session, self.runner, self.attempt, "interrupted", reason)
            self.runner, self.attempt = None, None
        if self.session.data["status"] != "complete":
            self.session.finish("stopped")
        self.closed = True

    # --- frames -----------------------------------------------------------------------------
    def frame(self) -> bool:
        """Events, update, draw and flip once; False once the window should close."""
        for event in pygame.event.get():
            self.handle(event)
        if not self.closed:
            self.update()
            self.draw()
            pygame.display.flip()
        return not self.closed

    def update(self) -> None:
        """Advance the running trial by one frame's worth of ticks (one at 60 Hz)."""
        if self.state != "trial" or self.paused or self.runner is None:
            return
        n = max(1, round(self.runner.driver.tick_hz / FPS))
        for _ in range(n):
            self.runner.step()
            if self.runner.done:
                self._end_trial()
                return

    def draw(self) -> None:
        """Draw the current screen."""
        screens.draw(self)


def run_window(
    session: Session, *, size: tuple[int, int] = (1100, 760), fullscreen: bool = False
) -> int:
    """Open the window and run the session until it is complete or the experimenter quits."""
    pygame.init()
    flags = pygame.FULLSCREEN if fullscreen else 0
    surface = pygame.display.set_mode((0, 0) if fullscreen else size, flags)
    pygame.display.set_caption(f"{session.study.name} - {session.data['participant']}")
    app = PilotApp(session, surface)
    try:
        FramePacer(FPS).run(app.frame)
    except BaseException as exc:
        app.quit(f"{type(exc).__name__}: {exc}")
        raise
    finally:
        pygame.quit()
    return 0
