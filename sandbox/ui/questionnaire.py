"""The questionnaire screen: one item at a time, answered by keyboard, mouse or gamepad.

Keyboard: the digit of an option answers at once; Left/Right (or A/D) move the highlight and
Enter or Space answers with it; Backspace goes back one item to change an answer. Mouse: click
an option. Gamepad: the left stick or the d-pad moves the highlight, A (button 0) answers,
B (button 1) goes back. Every answer goes to `on_answer(item_id, value)` at once (the session
saves it), then the next unanswered item appears.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import pygame

from sandbox.pilot.questionnaires import ITEMS, questionnaire_of
from sandbox.ui.theme import THEME, Fonts

AXIS_ON, AXIS_OFF = 0.6, 0.3  # stick deflection that moves the highlight once / re-arms it
_DIGITS = {getattr(pygame, f"K_{d}"): d for d in range(10)}
_DIGITS.update({getattr(pygame, f"K_KP{d}"): d for d in range(10)})


class QuestionnaireScreen:
    """Asks `item_ids` in order, skipping those already in `answers`.

    Args:
        item_ids: item ids in presentation order (the session's seeded order).
        answers: raw answers given so far (a resumed questionnaire), item id → value.
        on_answer: called with (item_id, value) for every answer, including changed ones.
    """

    def __init__(
        self,
        item_ids: Sequence[str],
        answers: Mapping[str, int],
        on_answer: Callable[[str, int], None],
        fonts: Fonts | None = None,
    ) -> None:
        self.items = list(item_ids)
        self.answers = dict(answers)
        self.on_answer = on_answer
        self.fonts = fonts or Fonts()
        self.index = self._first_open()
        self.cursor = self._initial_cursor()
        self.hover: int | None = None
        self._armed: dict[int, bool] = {}
        self._rects: list[tuple[int, pygame.Rect]] = []

    # --- state -----------------------------------------------------------------------------
    @property
    def done(self) -> bool:
        """True when every item has an answer."""
        return all(i in self.answers for i in self.items)

    @property
    def item_id(self) -> str | None:
        """The item on screen (None when done)."""
        return self.items[self.index] if self.index < len(self.items) else None

    def _first_open(self) -> int:
        return next((n for n, i in enumerate(self.items) if i not in self.answers), len(self.items))

    def _initial_cursor(self) -> int:
        iid = self.item_id
        if iid is None:
            return 0
        q = questionnaire_of(iid)
        return self.answers.get(iid, (q.low + q.high) // 2)

    def _answer(self, value: int) -> None:
        iid = self.item_id
        if iid is None:
            return
        q = questionnaire_of(iid)
        if not q.low <= value <= q.high:
            return
        self.answers[iid] = value
        self.on_answer(iid, value)
        self.index = self._first_open()  # after a changed answer, back to the first open item
        self.cursor = self._initial_cursor()

    def _back(self) -> None:
        if self.index > 0:
            self.index -= 1
            self.cursor = self._initial_cursor()

    def _move(self, step: int) -> None:
        iid = self.item_id
        if iid is not None:
            q = questionnaire_of(iid)
            self.cursor = min(max(self.cursor + step, q.low), q.high)

    # --- events ----------------------------------------------------------------------------
    def handle(self, event: pygame.event.Event) -> None:
        """Update from one pygame event (keys, mouse, gamepad)."""
        if self.item_id is None:
            return
        et = event.type
        if et == pygame.KEYDOWN:
            self._key(event.key)
        elif et == pygame.MOUSEMOTION:
            self.hover = self._hit(event.pos)
        elif et == pygame.MOUSEBUTTONDOWN and event.button == 1:
            value = self._hit(event.pos)
            if value is not None:
                self._answer(value)
        elif et == pygame.JOYHATMOTION and event.value[0] != 0:
            self._move(int(event.value[0]))
        elif et == pygame.JOYAXISMOTION and event.axis == 0:
            armed = self._armed.get(event.instance_id, True)
            if armed and abs(event.value) >= AXIS_ON:
                self._move(1 if event.value > 0 else -1)
                self._armed[event.instance_id] = False
            elif abs(event.value) <= AXIS_OFF:
                self._armed[event.instance_id] = True
        elif et == pygame.JOYBUTTONDOWN:
            if event.button == 0:
                self._answer(self.cursor)
            elif event.button == 1:
                self._back()

    def _key(self, key: int) -> None:
        if key in _DIGITS:
            self._answer(_DIGITS[key])
        elif key in (pygame.K_LEFT, pygame.K_a):
            self._move(-1)
        elif key in (pygame.K_RIGHT, pygame.K_d):
            self._move(1)
        elif key in (pygame.K_RETURN, pygame.K_KP_ENTER, pygame.K_SPACE):
            self._answer(self.cursor)
        elif key in (pygame.K_BACKSPACE, pygame.K_UP):
            self._back()

    def _hit(self, pos: tuple[int, int]) -> int | None:
        return next((v for v, r in self._rects if r.collidepoint(pos)), None)

    # --- drawing ---------------------------------------------------------------------------
    def layout(self, size: tuple[int, int]) -> list[tuple[int, pygame.Rect]]:
        """The option boxes (value, rect) for a window of `size` pixels."""
        iid = self.item_id
        if iid is None:
            return []
        q = questionnaire_of(iid)
        w, h = size
        box = int(min(84, (w - 80) / q.points - 10))
        gap = 10
        total = q.points * box + (q.points - 1) * gap
        x0, y = (w - total) // 2, int(h * 0.55)
        return [
            (q.low + n, pygame.Rect(x0 + n * (box + gap), y, box, box)) for n in range(q.points)
        ]

    def draw(self, surf: pygame.Surface) -> None:
        """Draw the current item, its scale and the progress."""
        f, t = self.fonts, THEME
        surf.fill(t.floor)
        w, h = surf.get_size()
        self._rects = self.layout((w, h))
        iid = self.item_id
        if iid is None:
            self._centre(surf, f.large, "Thank you.", h // 2)
            return
        q, item = questionnaire_of(iid), ITEMS[iid]
        done = sum(i in self.answers for i in self.items)
        self._centre(surf, f.small, f"Question {self.index + 1} of {len(self.items)}", 28, dim=True)
        self._centre(surf, f.normal, q.prompt, int(h * 0.22))
        self._centre(surf, f.huge if len(item.text) < 24 else f.large, item.text, int(h * 0.36))
        for value, rect in self._rects:
            chosen = self.answers.get(iid) == value
            lit = value == self.cursor or value == self.hover
            fill = t.left if chosen else (t.panel_edge if lit else t.panel)
            pygame.draw.rect(surf, fill, rect, border_radius=10)
            pygame.draw.rect(surf, t.text if lit else t.panel_edge, rect, 3 if lit else 1, 10)
            label = f.render(f.large, str(value), t.floor if chosen else t.text)
            surf.blit(label, label.get_rect(center=rect.center))
        by_value = dict(self._rects)
        for value, text in q.anchors:
            r = by_value[value]
            for n, line in enumerate(_wrap(text, 14)):
                s = f.render(f.small, line, t.text_dim)
                surf.blit(s, s.get_rect(midtop=(r.centerx, r.bottom + 10 + 18 * n)))
        hint = (
            f"keys {q.low}-{q.high} or click; arrows + Enter; Backspace: previous; "
            "gamepad: stick + A, B: previous"
        )
        self._centre(surf, f.small, hint, h - 30, dim=True)
        bar = pygame.Rect(40, 50, int((w - 80) * done / max(len(self.items), 1)), 4)
        pygame.draw.rect(surf, t.goal, bar)

    def _centre(
        self, surf: pygame.Surface, font: pygame.font.Font, text: str, y: int, dim: bool = False
    ) -> None:
        s = self.fonts.render(font, text, THEME.text_dim if dim else THEME.text)
        surf.blit(s, s.get_rect(center=(surf.get_width() // 2, y)))


def _wrap(text: str, width: int) -> list[str]:
    words, lines, line = text.split(), [], ""
    for word in words:
        if line and len(line) + 1 + len(word) > width:
            lines.append(line)
            line = word
        else:
            line = f"{line} {word}".strip()
    return lines + ([line] if line else [])
