"""Anti-aliased drawing primitives in pixel coordinates (pygame-ce draw and gfxdraw)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pygame
import pygame.gfxdraw

from sandbox.ui.theme import Colour

Point = tuple[float, float]


def polygon(
    surf: pygame.Surface, colour: Colour, pts: Sequence[Point], edge: Colour | None = None
) -> None:
    """A filled polygon with an anti-aliased outline (in `edge`, or its own colour)."""
    ipts = [(round(x), round(y)) for x, y in pts]
    if len(ipts) < 3:
        return
    pygame.gfxdraw.filled_polygon(surf, ipts, colour)
    pygame.gfxdraw.aapolygon(surf, ipts, edge or colour)


def disc(
    surf: pygame.Surface, colour: Colour, centre: Point, radius: float, edge: Colour | None = None
) -> None:
    """A filled anti-aliased disc, optionally with a 2 px rim."""
    r = max(radius, 1.0)
    pygame.draw.aacircle(surf, colour, centre, r)
    if edge is not None:
        pygame.draw.aacircle(surf, edge, centre, r, 2)


def ring(
    surf: pygame.Surface, colour: Colour, centre: Point, radius: float, width: int = 2
) -> None:
    """An anti-aliased circle outline."""
    pygame.draw.aacircle(surf, colour, centre, max(radius, 1.0), max(width, 1))


def line(surf: pygame.Surface, colour: Colour, a: Point, b: Point, width: float = 1.0) -> None:
    """A straight line with round caps; anti-aliased at any width."""
    if width <= 1.5:
        pygame.draw.aaline(surf, colour, a, b)
        return
    dx, dy = b[0] - a[0], b[1] - a[1]
    n = math.hypot(dx, dy)
    half = 0.5 * width
    if n < 1e-9:
        disc(surf, colour, a, half)
        return
    ox, oy = -dy / n * half, dx / n * half
    polygon(
        surf,
        colour,
        [
            (a[0] + ox, a[1] + oy),
            (b[0] + ox, b[1] + oy),
            (b[0] - ox, b[1] - oy),
            (a[0] - ox, a[1] - oy),
        ],
    )
    disc(surf, colour, a, half)
    disc(surf, colour, b, half)


def polyline(
    surf: pygame.Surface, colour: Colour, pts: np.ndarray | Sequence[Point], width: int = 1
) -> None:
    """Connected segments through `pts` `(n, 2)` px; wide lines get an anti-aliased centre."""
    p = np.asarray(pts, dtype=float).tolist()
    if len(p) < 2:
        return
    if width > 1:
        pygame.draw.lines(surf, colour, False, p, width)
        for q in (p[0], p[-1]):
            pygame.draw.circle(surf, colour, q, 0.5 * width)
    pygame.draw.aalines(surf, colour, False, p)


def arrow(
    surf: pygame.Surface, colour: Colour, a: Point, b: Point, width: float = 2.0, head: float = 8.0
) -> None:
    """An arrow from a to b (px) with a filled head `head` px long."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    n = math.hypot(dx, dy)
    if n < 1e-6:
        return
    ux, uy = dx / n, dy / n
    h = min(head, 0.8 * n)
    base = (b[0] - ux * h, b[1] - uy * h)
    line(surf, colour, a, base, width)
    w = 0.55 * h
    polygon(
        surf,
        colour,
        [b, (base[0] - uy * w, base[1] + ux * w), (base[0] + uy * w, base[1] - ux * w)],
    )


def dashed(
    surf: pygame.Surface, colour: Colour, pts: np.ndarray, dash: float = 8.0, width: int = 2
) -> None:
    """A dashed polyline through `pts` `(n, 2)` px."""
    p = np.asarray(pts, dtype=float)
    if len(p) < 2:
        return
    seg = np.diff(p, axis=0)
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    s = np.concatenate([[0.0], np.cumsum(lengths)])
    total = s[-1]
    starts = np.arange(0.0, total, 2 * dash)
    for s0 in starts:
        s1 = min(s0 + dash, total)
        a = _along(p, s, s0)
        b = _along(p, s, s1)
        line(surf, colour, a, b, width)


def _along(p: np.ndarray, s: np.ndarray, d: float) -> Point:
    i = int(np.clip(np.searchsorted(s, d) - 1, 0, len(p) - 2))
    seg = s[i + 1] - s[i]
    t = 0.0 if seg <= 0 else (d - s[i]) / seg
    q = p[i] + t * (p[i + 1] - p[i])
    return (float(q[0]), float(q[1]))


def rounded_panel(
    surf: pygame.Surface,
    rect: pygame.Rect,
    fill: tuple[int, ...],
    edge: Colour | None = None,
    radius: int = 10,
) -> None:
    """A rounded rectangle; `fill` may carry alpha (drawn through a temporary surface)."""
    if len(fill) == 4 and fill[3] < 255:
        tmp = pygame.Surface(rect.size, pygame.SRCALPHA)
        pygame.draw.rect(tmp, fill, tmp.get_rect(), border_radius=radius)
        surf.blit(tmp, rect.topleft)
    else:
        pygame.draw.rect(surf, fill[:3], rect, border_radius=radius)
    if edge is not None:
        pygame.draw.rect(surf, edge, rect, 1, border_radius=radius)
