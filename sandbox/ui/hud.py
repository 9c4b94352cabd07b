"""The side panel (trial, belief, planner, tuning, trial log) and the entropy trace. Pixels only;
the data comes from a `Tick`'s decision info and from the app's state. The boxes over the world
view (help, outcome banner, state strip, start card, tour caption, notices, `wrap`) are
`sandbox.ui.cards`."""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pygame

from sandbox.ui import draw
from sandbox.ui.theme import THEME, Colour, Fonts, Theme, lerp
from sandbox.ui.view import Overlays, strategy_colour

__all__ = [
    "TRACE_SECONDS",
    "Column",
    "EntropyTrace",
    "HudState",
    "bits",
    "draw_panel",
    "draw_trace",
]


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
