"""The boxes drawn over the world view: the help overlay listing every key, the outcome banner
of a finished trial, the one-line state strip (paused, ready), the start card of a trial waiting
for its person, the tour's caption and the short-lived notices; and `wrap`, which breaks their
text to a width in px. Pixels only: the text comes from the windows' state."""

from __future__ import annotations

from collections.abc import Sequence

import pygame

from agents.types import Outcome
from sandbox.ui import draw
from sandbox.ui.theme import THEME, Fonts, Theme


def draw_help(
    surf: pygame.Surface, fonts: Fonts, rows: Sequence[tuple[str, str]], theme: Theme = THEME
) -> pygame.Rect:
    """A centred box listing every key; returns its rectangle."""
    line_h = fonts.normal.get_linesize() + 2
    w = min(surf.get_width() - 40, 900)
    h = min(surf.get_height() - 40, 70 + line_h * len(rows))
    rect = pygame.Rect(0, 0, w, h)
    rect.center = surf.get_rect().center
    draw.rounded_panel(surf, rect, (255, 255, 255, 238), theme.panel_edge, 14)
    surf.blit(fonts.render(fonts.large, "Keys", theme.text), (rect.x + 24, rect.y + 14))
    y = rect.y + 56
    for key, what in rows:
        if y > rect.bottom - line_h:
            break
        surf.blit(fonts.render(fonts.normal, key, theme.left), (rect.x + 24, y))
        surf.blit(fonts.render(fonts.normal, what, theme.text), (rect.x + 250, y))
        y += line_h
    return rect


def draw_banner(
    surf: pygame.Surface,
    area: pygame.Rect,
    fonts: Fonts,
    outcome: Outcome,
    hint: str,
    theme: Theme = THEME,
    *,
    detail: str | None = None,
) -> pygame.Rect:
    """The outcome of a trial across the top of the world view: the headline, `detail` (a
    failure's cause; default `outcome.cause`) wrapped to the view, and the `hint` of keys."""
    ok = outcome.success
    head = f"Goal reached in {outcome.t:.1f} s" if ok else f"{outcome.kind.replace('_', ' ')}"
    white = (255, 255, 255)
    big = fonts.render(fonts.huge, head, white)
    width = area.w - 68
    text = hint if ok else (detail or outcome.cause)
    subs = [fonts.render(fonts.normal, line, white) for line in wrap(fonts.normal, text, width)]
    hint_img = fonts.render(fonts.small, hint, white) if not ok else None
    imgs = [big, *subs] + ([hint_img] if hint_img is not None else [])
    w = max(img.get_width() for img in imgs) + 48
    h = sum(img.get_height() + 2 for img in imgs) + 28
    rect = pygame.Rect(0, 0, min(w, area.w - 20), h)
    rect.midtop = (area.centerx, area.y + 16)
    colour = theme.good if ok else theme.bad
    draw.rounded_panel(surf, rect, (*colour, 235), None, 14)
    y = rect.y + 10
    for img in imgs:
        surf.blit(img, (rect.centerx - img.get_width() // 2, y))
        y += img.get_height() + 2
    return rect


def draw_strip(
    surf: pygame.Surface,
    area: pygame.Rect,
    fonts: Fonts,
    text: str,
    theme: Theme = THEME,
    *,
    top: bool = True,
) -> pygame.Rect:
    """A one-line state strip (paused, ready) across the top (or bottom) of the world view."""
    img = fonts.render(fonts.large, text, theme.text)
    rect = pygame.Rect(0, 0, img.get_width() + 40, img.get_height() + 16)
    if top:
        rect.midtop = (area.centerx, area.y + 14)
    else:
        rect.midbottom = (area.centerx, area.bottom - 40)
    draw.rounded_panel(surf, rect, (255, 255, 255, 235), theme.panel_edge, 12)
    surf.blit(img, (rect.x + 20, rect.y + 8))
    return rect


def draw_start_card(
    surf: pygame.Surface,
    area: pygame.Rect,
    fonts: Fonts,
    title: str,
    lines: Sequence[str],
    theme: Theme = THEME,
    *,
    top: bool = True,
) -> pygame.Rect:
    """The start screen of a trial waiting for its person, along the top (or, `top` False,
    the bottom) of the world view: the side the team is not on, so it stays visible."""
    w = min(area.w - 40, 760)
    body = [row for line in lines for row in wrap(fonts.normal, line, w - 48) + [""]][:-1]
    lh = fonts.normal.get_linesize()
    h = 30 + fonts.large.get_linesize() + sum(lh if row else lh // 2 for row in body)
    rect = pygame.Rect(0, 0, w, h)
    if top:
        rect.midtop = (area.centerx, area.y + 14)
    else:
        rect.midbottom = (area.centerx, area.bottom - 14)
    draw.rounded_panel(surf, rect, (255, 255, 255, 242), theme.panel_edge, 14)
    surf.blit(fonts.render(fonts.large, title, theme.text), (rect.x + 24, rect.y + 14))
    y = rect.y + 20 + fonts.large.get_linesize()
    for row in body:
        if row:
            surf.blit(fonts.render(fonts.normal, row, theme.text), (rect.x + 24, y))
        y += lh if row else lh // 2
    return rect


def wrap(font: pygame.font.Font, text: str, width: int) -> list[str]:
    """Split `text` into lines no wider than `width` px."""
    lines: list[str] = []
    for para in text.split("\n"):
        cur = ""
        for word in para.split():
            trial = f"{cur} {word}".strip()
            if font.size(trial)[0] <= width or not cur:
                cur = trial
            else:
                lines.append(cur)
                cur = word
        lines.append(cur)
    return lines


def draw_caption(
    surf: pygame.Surface,
    area: pygame.Rect,
    fonts: Fonts,
    title: str,
    body: str,
    footer: str,
    theme: Theme = THEME,
) -> pygame.Rect:
    """The tour's caption box along the bottom of the world view."""
    w = area.w - 32
    lines = wrap(fonts.normal, body, w - 40)
    lh = fonts.normal.get_linesize()
    h = 24 + fonts.large.get_linesize() + lh * len(lines) + fonts.small.get_linesize() + 16
    rect = pygame.Rect(area.x + 16, max(area.bottom - h - 12, area.y + 4), w, h)
    draw.rounded_panel(surf, rect, (255, 255, 255, 240), theme.panel_edge, 14)
    surf.blit(fonts.render(fonts.large, title, theme.text), (rect.x + 20, rect.y + 12))
    y = rect.y + 16 + fonts.large.get_linesize()
    for line in lines:
        surf.blit(fonts.render(fonts.normal, line, theme.text), (rect.x + 20, y))
        y += lh
    surf.blit(fonts.render(fonts.small, footer, theme.text_dim), (rect.x + 20, y + 4))
    return rect


def draw_notices(
    surf: pygame.Surface,
    area: pygame.Rect,
    fonts: Fonts,
    notices: Sequence[str],
    theme: Theme = THEME,
    clear_right: int = 0,
) -> list[pygame.Rect]:
    """Short-lived messages (a pad plugged in, a safety stop) at the world view's bottom, to
    the right of `clear_right` (px: the scale bar's end); the rectangles drawn."""
    y = area.bottom - 12
    x = max(area.x, clear_right) + 16
    drawn = []
    for text in reversed(list(notices)[-3:]):
        img = fonts.render(fonts.normal, text, theme.text)
        y -= img.get_height() + 10
        r = pygame.Rect(x, y - 4, img.get_width() + 20, img.get_height() + 8)
        draw.rounded_panel(surf, r, (255, 255, 255, 230), theme.panel_edge, 8)
        surf.blit(img, (r.x + 10, r.y + 4))
        drawn.append(r)
    return drawn
