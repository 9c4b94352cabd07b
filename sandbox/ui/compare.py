"""The tour's comparison page: two robots carrying the stick at the same time, side by side.

`Twin` is the second trial of such a page: a `LiveTrial` of its own (its own recording) with
the same scene, start, seed and scripted person as the app's trial, a `WorldRenderer` for the
right half of the world view, and the colour its entropy trace takes on the shared plot. The app
steps both trials together, tick for tick, so what differs between the halves is the robot.
`draw_compare_panel` is the side panel of the page: both beliefs, both entropy traces on one
plot, and when each belief fell below `LOW_BITS` for good. Pixels and bookkeeping only.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import pygame

from agents.spec import TrialSpec
from sandbox.input import InputHub
from sandbox.ui.hud import Column, EntropyTrace, _floats, draw_trace
from sandbox.ui.live import TITLES, LiveTrial
from sandbox.ui.render import WorldRenderer, strategy_colour
from sandbox.ui.theme import THEME, Colour, Fonts, Theme
from sandbox.ui.tuning import Tuner
from scenes.model import Scene

__all__ = ["FIRST_COLOUR", "SECOND_COLOUR", "Twin", "draw_compare_panel", "split"]

FIRST_COLOUR: Colour = THEME.text  # the app's trial (IC-MPC) on the shared plot
SECOND_COLOUR: Colour = (150, 60, 130)  # the twin (Vanilla-MPC)


class Twin:
    """The second robot of a comparison page (see the module docstring)."""

    def __init__(
        self, spec: TrialSpec, scene: Scene, hub: InputHub, fonts: Fonts, robot: str
    ) -> None:
        self.robot = robot
        self.live = LiveTrial(spec.but(robot=robot), scene, hub, Tuner())
        self.world = WorldRenderer(fonts)

    def begin(self, start: str, human: str) -> None:
        """Start its trial from `start` with `human` (the first trial's), waiting for Space."""
        self.live.begin(self.robot, start, human, wait=True)

    def close(self) -> None:
        """End its trial (recorded as aborted when it was running)."""
        self.live.discard("aborted", "the comparison page was left")


def split(area: pygame.Rect) -> tuple[pygame.Rect, pygame.Rect]:
    """The left and right halves of the world view."""
    half = area.w // 2
    return pygame.Rect(area.x, area.y, half, area.h), pygame.Rect(
        area.x + half, area.y, area.w - half, area.h
    )


@dataclass
class Side:
    """One robot of the comparison panel."""

    live: LiveTrial
    colour: Colour


def _state(live: LiveTrial) -> str:
    o = live.runner.outcome if live.runner is not None else None
    if o is None:
        return "waiting" if live.waiting else f"t = {live.tick.t if live.tick else 0.0:4.1f} s"
    return f"goal in {o.t:.1f} s" if o.success else f"{o.kind.replace('_', ' ')} at {o.t:.1f} s"


def draw_compare_panel(
    surf: pygame.Surface,
    rect: pygame.Rect,
    fonts: Fonts,
    state: str,
    sides: Sequence[Side],
    theme: Theme = THEME,
) -> None:
    """The comparison page's panel: the state, each robot's belief and outcome, both entropy
    traces on one plot with a key, and when each belief settled."""
    pygame.draw.rect(surf, theme.panel, rect)
    pygame.draw.line(surf, theme.panel_edge, rect.topleft, rect.bottomleft, 2)
    col = Column(surf, rect, fonts, theme)
    names = [TITLES.get(s.live.robot, s.live.robot) for s in sides]
    col.text(" vs ".join(names), fonts.large, theme.text, 0)
    col.text("same person, start and seed; left half, right half", fonts.small, theme.text_dim)
    col.text(state, fonts.normal, theme.text)
    traces: list[tuple[EntropyTrace, Colour, str]] = []
    n = 2
    for side, name in zip(sides, names, strict=True):
        info = side.live.tick.info if side.live.tick is not None else {}
        col.heading(f"{name}: {_state(side.live)}")
        post = _floats(info.get("posterior"))
        labels = list(info.get("strategies") or ["LEFT", "RIGHT"])
        n = max(len(post), 2)
        for i, p in enumerate(post):
            label = str(labels[i]) if i < len(labels) else f"S{i}"
            col.bar(label, p, strategy_colour(i, n), f"{100 * p:5.1f}%")
            col.y -= 2
        if post:
            col.text(f"entropy {float(info.get('entropy_bits', 0.0)):.2f} bits", fonts.small)
        else:
            col.text("(no plan yet)", fonts.small, theme.text_dim)
        traces.append((side.live.trace, side.colour, name))
    col.heading("Entropy of each belief")
    draw_trace(col, traces, max(1.0, math.log2(n)), height=120)
    for side, name in zip(sides, names, strict=True):
        low = side.live.low_since
        when = "not yet" if low is None else f"since {low:.1f} s"
        col.text(f"{name}: below 0.1 bit {when}", fonts.small, side.colour)
    foot = "Space: run / pause   .: step   Z: slow   R: restart"
    img = fonts.render(fonts.small, foot, theme.text_dim)
    surf.blit(img, (rect.x + 16, rect.bottom - img.get_height() - 10))


def draw_title(
    surf: pygame.Surface, area: pygame.Rect, fonts: Fonts, text: str, colour: Colour
) -> None:
    """The robot's name in the top-left corner of its half, with its trace's colour."""
    img = fonts.render(fonts.large, text, colour)
    pygame.draw.line(surf, colour, (area.x + 12, area.y + 20), (area.x + 34, area.y + 20), 4)
    surf.blit(img, (area.x + 42, area.y + 8))
