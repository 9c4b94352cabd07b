"""Drawing the pilot window's screens (`sandbox.ui.pilot.PilotApp` holds the state)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import pygame

from sandbox.ui import draw as prim
from sandbox.ui.cards import draw_help, wrap
from sandbox.ui.theme import THEME

if TYPE_CHECKING:
    from sandbox.ui.pilot import PilotApp

REASONS = (
    "participant let go of or dropped the stick",
    "participant misunderstood the instructions",
    "participant started before the signal",
    "tracking, input or software problem",
    "experimenter stopped the robot for safety",
    "other",
)
KEYS_HELP = (
    ("P", "pause / resume the trial"),
    ("R", "repeat the running trial, or (start screen) the one just finished"),
    ("X", "abort the running trial (counts as failed)"),
    ("Esc", "quit (Y confirms); resume later with --resume"),
    ("I J K L / pad 2", "drive the robot in practice rounds"),
    ("F1", "show / hide this"),
)

PRESS_START = "Press Space or the A button to start"
PRESS_CONTINUE = "Press Space or the A button to continue"


def _lines(app: PilotApp, rows: list[tuple[str, str]], y0: float | None = None) -> None:
    """Centred lines of (font size, text), starting at `y0` (default: vertically centred)."""
    surf, f = app.surface, app.fonts
    fonts = {"huge": f.huge, "large": f.large, "normal": f.normal, "small": f.small}
    w, h = surf.get_size()
    imgs = [
        f.render(fonts[size], text, THEME.text_dim if size == "small" else THEME.text)
        for size, text in rows
    ]
    total = sum(i.get_height() + 18 for i in imgs)
    y = (h - total) / 2 if y0 is None else y0
    for img in imgs:
        surf.blit(img, img.get_rect(midtop=(w // 2, round(y))))
        y += img.get_height() + 18


def _start(app: PilotApp) -> None:
    step, study = app.step, app.session.study
    assert step is not None
    app.surface.fill(THEME.floor)
    if step.phase == "practice":
        rows = [("huge", f"Practice round {step.trial + 1} of {study.practice.rounds}")]
    else:
        blocks = len(study.conditions)
        rows = [
            ("large", f"Part {step.block + 1} of {blocks}"),
            ("huge", f"Trial {step.trial + 1} of {len(study.starts)}"),
        ]
    rows += [("normal", ""), ("normal", PRESS_START)]
    _lines(app, rows)


def _trial(app: PilotApp) -> None:
    assert app.view is not None
    app.surface.fill(THEME.background)
    tick = app.runner.last_tick if app.runner is not None else None
    app.renderer.draw(app.surface, app.view, tick)
    if app.paused:
        _box(app, ["Paused"], "P: resume")


def _successes(app: PilotApp) -> None:
    step = app.step
    assert step is not None
    ok, n = app.session.successes(step.block)
    app.surface.fill(THEME.floor)
    word = "trial" if n == 1 else "trials"
    _lines(
        app,
        [
            ("huge", f"You succeeded in {ok} of {n} {word}."),
            ("normal", ""),
            ("normal", "Next: a few questions about the robot you just worked with."),
            ("normal", PRESS_CONTINUE),
        ],
    )


def _done(app: PilotApp) -> None:
    app.surface.fill(THEME.floor)
    _lines(app, [("huge", "Thank you!"), ("normal", "The session is complete.")])


def _box(app: PilotApp, lines: list[str], footer: str) -> pygame.Rect:
    """A centred panel with a title, lines and a footer, over whatever is drawn."""
    surf, f = app.surface, app.fonts
    width = min(surf.get_width() - 60, 760)
    body = [ln for text in lines[1:] for ln in wrap(f.normal, text, width - 48)]
    lh = f.normal.get_linesize() + 4
    h = 40 + f.large.get_linesize() + lh * len(body) + f.small.get_linesize() + 24
    rect = pygame.Rect(0, 0, width, h)
    rect.center = surf.get_rect().center
    prim.rounded_panel(surf, rect, (255, 255, 255, 242), THEME.panel_edge, 14)
    surf.blit(f.render(f.large, lines[0], THEME.text), (rect.x + 24, rect.y + 18))
    y = rect.y + 26 + f.large.get_linesize()
    for ln in body:
        surf.blit(f.render(f.normal, ln, THEME.text), (rect.x + 24, y))
        y += lh
    surf.blit(f.render(f.small, footer, THEME.text_dim), (rect.x + 24, y + 8))
    return rect


def _reason(app: PilotApp) -> None:
    draw(app, app.back_to)
    verb = "Repeat" if app.reason_for == "repeat" else "Abort"
    what = "this trial" if app.back_to == "trial" else "the trial just finished"
    lines = [f"{verb} {what}: why?"]
    lines += [f"{n}  {r}" for n, r in enumerate(REASONS, 1)]
    lines.append(f"> {app.reason_text}_")
    _box(app, lines, "1-6 choose, or type a reason and press Enter; Esc: cancel")


def _confirm_quit(app: PilotApp) -> None:
    draw(app, app.back_to)
    running = " The running trial is kept and marked interrupted." if app.runner else ""
    _box(
        app,
        ["Quit the session?", f"Resume later with --resume.{running}"],
        "Y: quit; any other key: continue",
    )


def _questionnaire(app: PilotApp) -> None:
    assert app.quest is not None
    app.quest.draw(app.surface)


SCREENS = {
    "start": _start,
    "trial": _trial,
    "successes": _successes,
    "questionnaire": _questionnaire,
    "reason": _reason,
    "confirm_quit": _confirm_quit,
    "done": _done,
}


def draw(app: PilotApp, state: str | None = None) -> None:
    """Draw `state` (default: the app's) and, when on, the experimenter's key list."""
    SCREENS[state or app.state](app)
    if state is None and app.help:
        s = app.session
        nxt = app.step.index + 1 if app.step is not None else len(s.steps)
        rows = [(f"{s.data['participant']} / {s.study.name}", f"step {nxt} of {len(s.steps)}")]
        draw_help(app.surface, app.fonts, rows + list(KEYS_HELP))
