"""The camera: the only place where metres become pixels (map frame y up, screen y down), and
`CameraMouse`, the mouse that zooms and pans it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pygame


@dataclass(frozen=True)
class Camera:
    """Maps the map frame (m, y up) into a pixel viewport (y down), uniform scale, centred.

    Attributes:
        centre: map point (m) drawn at the viewport centre.
        scale: pixels per metre.
        viewport: (left, top, width, height) in pixels.
    """

    centre: tuple[float, float]
    scale: float
    viewport: tuple[int, int, int, int]

    @classmethod
    def fit(
        cls,
        bounds: tuple[float, float, float, float],
        viewport: tuple[int, int, int, int],
        margin: float = 0.25,
    ) -> Camera:
        """A camera showing `bounds` = (x_min, x_max, y_min, y_max) m plus `margin` m around."""
        x0, x1, y0, y1 = bounds
        w_m, h_m = (x1 - x0) + 2 * margin, (y1 - y0) + 2 * margin
        _, _, w_px, h_px = viewport
        scale = max(min(w_px / max(w_m, 1e-6), h_px / max(h_m, 1e-6)), 1e-3)
        return cls((0.5 * (x0 + x1), 0.5 * (y0 + y1)), scale, viewport)

    def zoomed(self, factor: float, about: tuple[float, float] | None = None) -> Camera:
        """The camera zoomed by `factor` keeping the map point `about` (m) fixed on screen."""
        ax, ay = about if about is not None else self.centre
        cx, cy = self.centre
        cx, cy = ax + (cx - ax) / factor, ay + (cy - ay) / factor
        return Camera((cx, cy), self.scale * factor, self.viewport)

    def panned(self, dx_px: float, dy_px: float) -> Camera:
        """The camera moved so the picture shifts by (dx, dy) pixels."""
        cx, cy = self.centre
        return Camera((cx - dx_px / self.scale, cy + dy_px / self.scale), self.scale, self.viewport)

    def px(self, x: float, y: float) -> tuple[float, float]:
        """Pixel position of the map point (x, y) m."""
        left, top, w, h = self.viewport
        return (
            left + 0.5 * w + (x - self.centre[0]) * self.scale,
            top + 0.5 * h - (y - self.centre[1]) * self.scale,
        )

    def px_array(self, xy: np.ndarray) -> np.ndarray:
        """Pixel positions `(..., 2)` float of map points `(..., 2)` m."""
        left, top, w, h = self.viewport
        p = np.asarray(xy, dtype=float)
        out = np.empty_like(p)
        out[..., 0] = left + 0.5 * w + (p[..., 0] - self.centre[0]) * self.scale
        out[..., 1] = top + 0.5 * h - (p[..., 1] - self.centre[1]) * self.scale
        return out

    def metres(self, px: float, py: float) -> tuple[float, float]:
        """Map point (m) under the pixel (px, py)."""
        left, top, w, h = self.viewport
        return (
            self.centre[0] + (px - left - 0.5 * w) / self.scale,
            self.centre[1] - (py - top - 0.5 * h) / self.scale,
        )

    def length(self, metres: float) -> float:
        """A length in pixels."""
        return metres * self.scale


class CameraMouse:
    """The mouse on the world view: the wheel zooms about the pointer, a left or right drag pans."""

    def __init__(self) -> None:
        self._drag: tuple[int, int] | None = None  # px where the drag was last seen

    def handle(self, event: pygame.event.Event, cam: Camera | None) -> tuple[Camera | None, bool]:
        """The camera after `event`, and True when the event is used up (a zoom or a pan step);
        button presses and releases are left for the key map too."""
        et = event.type
        if et == pygame.MOUSEWHEEL and cam is not None:
            return cam.zoomed(1.1**event.y, cam.metres(*pygame.mouse.get_pos())), True
        if et == pygame.MOUSEBUTTONDOWN and event.button in (1, 3):
            self._drag = event.pos
        elif et == pygame.MOUSEBUTTONUP:
            self._drag = None
        elif et == pygame.MOUSEMOTION and self._drag is not None and cam is not None:
            dx, dy = event.pos[0] - self._drag[0], event.pos[1] - self._drag[1]
            self._drag = event.pos
            return cam.panned(dx, dy), True
        return cam, False
