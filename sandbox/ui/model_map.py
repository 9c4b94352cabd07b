"""The model overlay (the paper's inference figure): the prior P(strategy | p) as a colour map
over the workspace and the most likely action of the likelihood as arrows on a grid.

The numbers come from the inference modules themselves (`agents.icmpc.reference` for the
released single-obstacle model, `agents.icmpc.paper` for the paper's model with m obstacles).
The paper's prior needs the path's winding numbers; the map shows a path that came from behind
the obstacles (`winding.initial_winding` at each point), the setting of the study's starts.
The rendered surface is cached per scene, model, strategy and camera.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pygame

from sandbox.ui import draw
from sandbox.ui.camera import Camera
from sandbox.ui.theme import THEME, Colour, lerp
from scenes.model import Scene

CELL_PX = 6  # colour map resolution, pixels per cell
ARROW_SPACING = 0.3  # m between arrows
ARROW_LENGTH = 0.14  # m
MAP_ALPHA = 150


@dataclass(frozen=True)
class ModelField:
    """The model sampled on grids: `prior` (ny, nx) over `xs`, `ys` and arrows `(n, 2)` + dirs."""

    xs: np.ndarray  # (nx,) m
    ys: np.ndarray  # (ny,) m
    prior: np.ndarray  # (ny, nx) P(strategy | p)
    arrow_xy: np.ndarray  # (n, 2) m
    arrow_dir: np.ndarray  # (n, 2) unit vectors, zero for "no action"


def strategy_count(scene: Scene) -> int:
    """Number of strategies 2^m of a scene (1 without obstacles)."""
    return 2 ** len(scene.obstacles)


def model_for(scene: Scene, profile: str | None) -> str:
    """'reference' for one obstacle unless the paper profile is asked for; else 'paper'."""
    return "reference" if len(scene.obstacles) == 1 and profile != "paper" else "paper"


def _grid(x0: float, x1: float, y0: float, y1: float, step: float) -> tuple[np.ndarray, ...]:
    xs = np.arange(x0 + 0.5 * step, x1, step)
    ys = np.arange(y0 + 0.5 * step, y1, step)
    gx, gy = np.meshgrid(xs, ys)
    return xs, ys, np.stack([gx.ravel(), gy.ravel()], axis=-1)


def sample_field(scene: Scene, model: str, strategy: int, cell: float) -> ModelField:
    """Evaluate the prior for `strategy` on a `cell`-metre grid and the likelihood's mode.

    Args:
        scene: gives the workspace, obstacle centres and goal.
        model: "reference" (one obstacle, method.md §3) or "paper" (§5).
        strategy: column index (0 = LEFT for one obstacle).
        cell: colour-map cell size, m.
    """
    from agents.icmpc import paper, reference, winding
    from agents.icmpc._common import DIRECTIONS

    ws = scene.workspace
    obstacles = scene.obstacle_centres()
    goal = np.asarray(scene.goal, dtype=float)
    xs, ys, pts = _grid(ws.x_min, ws.x_max, ws.y_min, ws.y_max, cell)
    _, _, apts = _grid(ws.x_min, ws.x_max, ws.y_min, ws.y_max, ARROW_SPACING)
    if model == "reference":
        o = obstacles[0]
        prior = reference.prior(pts, o, goal)[:, strategy]
        lik = reference.action_likelihood(apts, o, goal)[:, strategy, :]  # (n, 9)
        k = np.argmax(lik, axis=-1)
        dirs = np.where((k < 8)[:, None], DIRECTIONS[np.minimum(k, 7)], 0.0)
    else:
        w = winding.initial_winding(pts, obstacles, goal)
        prior = paper.prior(w)[:, strategy]
        aw = winding.initial_winding(apts, obstacles, goal)
        dirs = paper.nominal_directions(apts, aw, obstacles, goal)[:, strategy, :]
    keep = np.ones(len(apts), dtype=bool)
    for ob in scene.obstacles:
        keep &= ob.distance(apts) >= 0.05
    return ModelField(xs, ys, prior.reshape(len(ys), len(xs)), apts[keep], dirs[keep])


def colour_ramp(p: np.ndarray, colour: Colour, low: Colour = (255, 255, 255)) -> np.ndarray:
    """RGB `(..., 3)` uint8: white at p = 0 to `colour` at p = 1."""
    c0, c1 = np.asarray(low, float), np.asarray(colour, float)
    t = np.clip(np.asarray(p, float), 0.0, 1.0)[..., None]
    return (c0 + (c1 - c0) * t).astype(np.uint8)


class ModelOverlay:
    """Draws the model overlay for one strategy; caches the surface until the inputs change."""

    def __init__(self) -> None:
        self._key: tuple[object, ...] | None = None
        self._surf: pygame.Surface | None = None
        self._origin = (0, 0)

    def draw(
        self,
        surf: pygame.Surface,
        cam: Camera,
        scene: Scene,
        model: str,
        strategy: int,
        colour: Colour,
    ) -> None:
        """Blit the cached map (rebuilt when scene, model, strategy or camera change)."""
        key = (id(scene), scene.name, model, strategy, cam)
        if key != self._key or self._surf is None:
            self._surf, self._origin = self._build(cam, scene, model, strategy, colour)
            self._key = key
        surf.blit(self._surf, self._origin)

    def _build(
        self, cam: Camera, scene: Scene, model: str, strategy: int, colour: Colour
    ) -> tuple[pygame.Surface, tuple[int, int]]:
        ws = scene.workspace
        cell = max(CELL_PX / cam.scale, 0.01)
        f = sample_field(scene, model, strategy, cell)
        x0, y1 = cam.px(ws.x_min, ws.y_max)
        x1, y0 = cam.px(ws.x_max, ws.y_min)
        w, h = max(int(round(x1 - x0)), 1), max(int(round(y0 - y1)), 1)
        rgb = colour_ramp(f.prior[::-1], colour)  # rows top (y max) to bottom
        small = pygame.surfarray.make_surface(np.ascontiguousarray(rgb.transpose(1, 0, 2)))
        out = pygame.Surface((w, h), pygame.SRCALPHA)
        out.blit(pygame.transform.smoothscale(small, (w, h)), (0, 0))
        alpha = pygame.surfarray.pixels_alpha(out)
        alpha[:] = MAP_ALPHA
        del alpha  # unlock the surface
        grey = lerp(THEME.text_dim, (255, 255, 255), 0.1)
        off = np.array([x0, y1])
        half = 0.5 * ARROW_LENGTH
        for p, d in zip(f.arrow_xy, f.arrow_dir, strict=True):
            c = np.asarray(cam.px(*p)) - off
            if not d.any():
                draw.disc(out, grey, (c[0], c[1]), 2.0)
                continue
            a = cam.px(*(p - half * d))
            b = cam.px(*(p + half * d))
            draw.arrow(
                out,
                grey,
                (a[0] - off[0], a[1] - off[1]),
                (b[0] - off[0], b[1] - off[1]),
                width=1.5,
                head=max(0.05 * cam.scale, 5.0),
            )
        return out, (int(round(x0)), int(round(y1)))
