"""The environments' view: the world drawn by `WorldRenderer`, as `play` draws it, either in a
window (render_mode "human", paced at the environment's step rate) or offscreen into an RGB
array (render_mode "rgb_array").
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pygame

from agents.types import Tick
from sandbox.ui.frames import FramePacer
from sandbox.ui.render import Overlays, View, WorldRenderer
from sandbox.ui.theme import THEME, Fonts
from scenes.model import Scene

__all__ = ["EnvView"]

SIZE = (960, 720)  # px, the window and the arrays


class EnvView:
    """Draws an environment's current tick.

    Args:
        scene: the task. mode: "human" (a window) or "rgb_array" (offscreen).
        fps: the window's frame rate, Hz (one frame per environment step).
    """

    def __init__(self, scene: Scene, mode: str, fps: float, size: tuple[int, int] = SIZE) -> None:
        self.scene, self.mode = scene, mode
        if not pygame.get_init():
            pygame.init()
        if mode == "human":
            self.surface = pygame.display.set_mode(size)
            pygame.display.set_caption(f"cotransport: {scene.name}")
        else:
            self.surface = pygame.Surface(size)
        self.renderer = WorldRenderer(Fonts())
        self.renderer.fit(scene, (0, 0, *size))
        self.pacer = FramePacer(fps)
        self.overlays = Overlays(tuning=False)

    def frame(self, tick: Tick | None, trail: Sequence[tuple[float, float]]) -> np.ndarray | None:
        """Draw `tick` (None: the empty scene) with the stick's path `trail` (m); returns the
        frame as an `(H, W, 3)` uint8 array offscreen, None in a window."""
        self.surface.fill(THEME.background)
        self.renderer.draw(self.surface, View(self.scene, self.overlays, list(trail)), tick)
        if self.mode == "human":
            pygame.event.pump()
            pygame.display.flip()
            self.pacer.run(lambda: True, frames=1)
            return None
        return np.ascontiguousarray(pygame.surfarray.array3d(self.surface).transpose(1, 0, 2))

    def close(self) -> None:
        """Close the window (an offscreen view has nothing to close)."""
        if self.mode == "human" and pygame.display.get_init():
            pygame.display.quit()
