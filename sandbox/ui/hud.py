"""The side panel (trial, belief, planner, tuning, trial log), the entropy trace, the help
overlay, the outcome banner and the tour's captions. Pixels only; the data comes from a `Tick`'s
decision info and from the app's state."""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pygame

from agents.types import Outcome
from sandbox.ui import draw
from sandbox.ui.render import Overlays, strategy_colour
from sandbox.ui.theme import THEME, Colour, Fonts, Theme, lerp

TRACE_SECONDS = 20.0  # s of entropy history on the trace


@dataclass
class HudState:
    """What the panel says besides the tick's info."""

    title: str = ""
    subtitle: str = ""
    state: str = ""  # waiting, running, paused, finished and why
    status: str = ""  # time, speed, pull
    person: str = ""
    tuning: list[tuple[str, str, bool]] = field(default_factory=list)  # name, value, selected
    trials: list[tuple[str, bool]] = field(default_factory=list)  # text, success
    notices: list[str] = field(default_factory=list)
    frame_ms: float | None = None
    side_hint: str = ""  # where the team's LEFT is on screen


class EntropyTrace:
    """The last `TRACE_SECONDS` of (t s, H bits) for the scrolling trace."""

    def __init__(self) -> None:
        self.t: deque[float] = deque()
        self.h: deque[float] = deque()

    def clear(self) -> None:
        """Forget the history (a new trial)."""
        self.t.clear()
        self.h.clear()

    def add(self, t: float, h: float) -> None:
        """Append a sample; drop the ones older than the window."""
        if self.t and t < self.t[-1]:
            self.clear()  # time went back: a replay seek or a new trial
        if self.t and t == self.t[-1]:
            return
        self.t.append(t)
        self.h.append(h)
        while self.t and self.t[0] < t - TRACE_SECONDS:
            self.t.popleft()
            self.h.popleft()


class Column:
    """A cursor that lays out text and widgets down a panel."""

    def __init__(self, surf: pygame.Surface, rect: pygame.Rect, fonts: Fonts, theme: Theme):
        self.surf, self.rect, self.fonts, self.theme = surf, rect, fonts, theme
        self.x, self.y, self.w = rect.x + 16, rect.y + 12, rect.w - 32

    def text(
        self,
        s: str,
        font: pygame.font.Font | None = None,
        colour: Colour | None = None,
        gap: int = 2,
    ) -> None:
        """One line of text."""
        img = self.fonts.render(font or self.fonts.normal, s, colour or self.theme.text)
        self.surf.blit(img, (self.x, self.y))
        self.y += img.get_height() + gap

    def heading(self, s: str) -> None:
        """A section heading with a rule above it."""
        self.y += 6
        pygame.draw.line(
            self.surf, self.theme.panel_edge, (self.x, self.y), (self.x + self.w, self.y), 1
        )
        self.y += 6
        self.text(s, self.fonts.normal, self.theme.text_dim, 4)

    def bar(
        self,
        label: str,
        value: float,
        colour: Colour,
        right: str,
        vmax: float = 1.0,
        right_w: int = 64,
    ) -> None:
        """A labelled horizontal bar, `value` of `vmax`, with `right` in `right_w` px after it."""
        lab = self.fonts.render(self.fonts.small, label, self.theme.text)
        txt = self.fonts.render(self.fonts.small, right, self.theme.text)
        lw = 92
        bw = self.w - lw - right_w
        self.surf.blit(lab, (self.x, self.y + 1))
        box = pygame.Rect(self.x + lw, self.y, bw, 16)
        pygame.draw.rect(self.surf, lerp(colour, (255, 255, 255), 0.8), box, border_radius=4)
        frac = 0.0 if vmax <= 0 else float(np.clip(value / vmax, 0.0, 1.0))
        if frac > 0:
            pygame.draw.rect(
                self.surf, colour, (box.x, box.y, max(int(bw * frac), 2), 16), border_radius=4
            )
        self.surf.blit(txt, (box.right + 8, self.y + 1))
        self.y += 21


def _floats(value: Any) -> list[float]:
    if value is None:
        return []
    try:
        return [float(v) for v in np.asarray(value, dtype=float).ravel()]
    except (TypeError, ValueError):
        return []


def draw_panel(
    surf: pygame.Surface,
    rect: pygame.Rect,
    fonts: Fonts,
    hud: HudState,
    info: Mapping[str, Any],
    trace: EntropyTrace,
    overlays: Overlays,
    theme: Theme = THEME,
) -> None:
    """The side panel: header, belief, planner, tuning, trials."""
    pygame.draw.rect(surf, theme.panel, rect)
    pygame.draw.line(surf, theme.panel_edge, rect.topleft, rect.bottomleft, 2)
    col = Column(surf, rect, fonts, theme)
    col.text(hud.title, fonts.large, theme.text, 0)
    col.text(hud.subtitle, fonts.small, theme.text_dim)
    col.text(hud.state, fonts.normal, theme.text, 0)
    col.text(hud.status, fonts.small, theme.text)
    col.text(f"person: {hud.person}", fonts.small, theme.text_dim)
    if "error" in info:
        col.text(f"controller error: {str(info['error'])[:40]}", fonts.small, theme.bad)
    if overlays.belief:
        _belief(col, info, trace, hud.side_hint)
    if overlays.planner:
        _planner(col, info)
    if overlays.tuning and hud.tuning:
        col.heading("Live tuning   (T: next, -/+: change)")
        for name, value, sel in hud.tuning:
            c = theme.text if sel else theme.text_dim
            col.text(f"{'>' if sel else ' '} {name:<12s} {value}", fonts.normal, c, 1)
    if hud.trials:
        col.heading("Trials")
        for text, ok in hud.trials[-6:]:
            col.text(text, fonts.small, theme.good if ok else theme.bad, 1)
    foot = "H: help   Esc: quit"
    if hud.frame_ms is not None:
        foot += f"   frame {hud.frame_ms:4.1f} ms"
    img = fonts.render(fonts.small, foot, theme.text_dim)
    surf.blit(img, (rect.x + 16, rect.bottom - img.get_height() - 10))


def _belief(col: Column, info: Mapping[str, Any], trace: EntropyTrace, side_hint: str) -> None:
    th = col.theme
    post = _floats(info.get("posterior"))
    if not post:
        col.heading("Belief")
        what = "no plan yet" if not info else "this controller has no belief"
        col.text(f"({what})", col.fonts.small, th.text_dim)
        return
    labels = list(info.get("strategies") or [f"S{i}" for i in range(len(post))])
    n = len(post)
    col.heading("Belief: which side will the team pass?")
    if side_hint:
        col.text(side_hint, col.fonts.small, th.text_dim)
    for i, p in enumerate(post):
        name = str(labels[i]) if i < len(labels) else f"S{i}"
        short = ",".join(part[:1] for part in name.split(",")) if "," in name else name
        col.bar(short, p, strategy_colour(i, n, th), f"{100 * p:5.1f}%")
    h = float(info.get("entropy_bits", 0.0))
    wind = _floats(info.get("winding"))
    wtxt = "  ".join(f"{w:+.2f}" for w in wind)
    col.text(f"entropy {h:.2f} bits   winding {wtxt}", col.fonts.small, th.text)
    draw_trace(col, [(trace, th.text, "")], max(np.log2(max(n, 2)), 1.0))


def bits(h: float) -> str:
    """`h` bits as text: "1 bit", "2 bits"."""
    return f"{h:g} bit" + ("" if h == 1 else "s")


def draw_trace(
    col: Column,
    traces: Sequence[tuple[EntropyTrace, Colour, str]],
    hmax: float,
    height: int = 64,
) -> None:
    """The entropy plot: its label above it, then each trace (colour, name for the key) on one
    axis from 0 (bottom) to `hmax` bits (top), `TRACE_SECONDS` across: from the trial's start
    while it fits, then scrolling with the latest at the right."""
    th = col.theme
    col.text(
        f"entropy: bottom 0, top {bits(hmax)}; {TRACE_SECONDS:g} s across",
        col.fonts.small,
        th.text_dim,
    )
    box = pygame.Rect(col.x, col.y + 2, col.w, height)
    pygame.draw.rect(col.surf, (255, 255, 255), box)
    pygame.draw.rect(col.surf, th.panel_edge, box, 1)
    yy = box.bottom - 0.5 * box.h
    pygame.draw.line(col.surf, th.grid, (box.x, yy), (box.right, yy))
    t_now = max((tr.t[-1] for tr, _, _ in traces if tr.t), default=0.0)
    t0 = max(0.0, t_now - TRACE_SECONDS)  # the trace grows from the left, then scrolls
    for trace, colour, _ in traces:
        if len(trace.t) > 1:
            t = np.asarray(trace.t)
            h = np.asarray(trace.h)
            x = box.x + (t - t0) / TRACE_SECONDS * box.w
            y = box.bottom - 3 - np.clip(h / hmax, 0, 1) * (box.h - 6)
            draw.polyline(col.surf, colour, np.stack([x, y], axis=-1), 2)
    col.y = box.bottom + 4
    names = [(name, colour) for _, colour, name in traces if name]
    if names:
        lx = col.x
        for name, colour in names:
            pygame.draw.line(col.surf, colour, (lx, col.y + 8), (lx + 18, col.y + 8), 3)
            img = col.fonts.render(col.fonts.small, name, th.text)
            col.surf.blit(img, (lx + 24, col.y + 1))
            lx += img.get_width() + 44
        col.y += 20


def _planner(col: Column, info: Mapping[str, Any]) -> None:
    th = col.theme
    terms = [(k, info.get(k)) for k in ("cost_obs", "cost_ent", "cost_goal")]
    ms = info.get("plan_ms")
    if all(v is None for _, v in terms) and ms is None:
        return
    col.heading("Planner: cost of the chosen plan")
    vals = [max(float(v), 0.0) for _, v in terms if v is not None]
    total = sum(vals)
    if vals:
        col.text(f"bars: each term's share of the total {total:.2f}", col.fonts.small, th.text_dim)
    names = {"cost_obs": "obstacle", "cost_ent": "entropy", "cost_goal": "goal"}
    colours = {"cost_obs": th.obstacle, "cost_ent": th.left, "cost_goal": th.goal}
    for k, v in terms:
        if v is not None:
            share = max(float(v), 0.0) / total if total > 0 else 0.0
            right = f"{100 * share:3.0f}%  {float(v):.2f}"
            col.bar(names[k], share, colours[k], right, right_w=104)
    extra = []
    if ms is not None:
        extra.append(f"plan {float(ms):.1f} ms")
    if info.get("stopped"):
        extra.append("stopped at the goal")
    if info.get("nonfinite_costs"):
        extra.append(f"{int(info['nonfinite_costs'])} bad samples")
    if extra:
        col.text("   ".join(extra), col.fonts.small, th.text)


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
) -> list[pygame.Rect]:
    """Short-lived messages (a pad plugged in, a safety stop) at the world view's bottom; the
    rectangles drawn."""
    y = area.bottom - 12
    drawn = []
    for text in reversed(list(notices)[-3:]):
        img = fonts.render(fonts.normal, text, theme.text)
        y -= img.get_height() + 10
        r = pygame.Rect(area.x + 16, y - 4, img.get_width() + 20, img.get_height() + 8)
        draw.rounded_panel(surf, r, (255, 255, 255, 230), theme.panel_edge, 8)
        surf.blit(img, (r.x + 10, r.y + 4))
        drawn.append(r)
    return drawn
