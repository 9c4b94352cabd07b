"""Draws a `Scene` and a `Tick` to scale: the workspace marking, obstacles, walls and goal (a
cached layer), the stick's path so far, the Stretch with its heading and arm, the stick and
the person, and the in-world overlays (planner rollouts and plan, the person's predicted path,
the belief beside each obstacle: `sandbox.ui.world_overlays`; the model map). Metres become
pixels through `Camera` only. What a frame shows (`Overlays`, `View`) and the strategies' names
and colours are `sandbox.ui.view`, importable from here too.
"""

from __future__ import annotations

import math

import numpy as np
import pygame

from agents.geometry import stick_pose_scalar
from agents.types import Tick
from sandbox.ui import draw
from sandbox.ui.camera import Camera
from sandbox.ui.model_map import MAP_ALPHA, ModelOverlay, colour_ramp, model_for
from sandbox.ui.theme import THEME, Colour, Fonts, Theme, lerp
from sandbox.ui.view import (
    OPPOSITE,
    SIDE_NAMES,
    Overlays,
    View,
    left_on_screen,
    side_marginals,
    strategy_colour,
    strategy_name,
)
from sandbox.ui.world_overlays import draw_belief, draw_planner
from scenes.model import Scene

__all__ = [
    "OPPOSITE",
    "SIDE_NAMES",
    "STICK_WIDTH",
    "Overlays",
    "View",
    "WorldRenderer",
    "left_on_screen",
    "side_marginals",
    "strategy_colour",
    "strategy_name",
]

SCALE_BAR_X, SCALE_LABEL_GAP = 14, 6  # px: the scale bar's left end, the gap to its label

Point = tuple[float, float]
STICK_WIDTH = 0.035  # m, drawn width of the stick


class WorldRenderer:
    """Draws the world part of a frame into a viewport of a surface."""

    def __init__(self, fonts: Fonts, theme: Theme = THEME) -> None:
        self.fonts, self.theme = fonts, theme
        self.camera: Camera | None = None
        self._static: pygame.Surface | None = None
        self._static_key: tuple[object, ...] | None = None
        self.model = ModelOverlay()

    def fit(self, scene: Scene, viewport: tuple[int, int, int, int]) -> Camera:
        """Point the camera at the whole workspace (and walls) inside `viewport` px."""
        ws = scene.workspace
        xs = [ws.x_min, ws.x_max] + [p for w in scene.walls for p in (w.a[0], w.b[0])]
        ys = [ws.y_min, ws.y_max] + [p for w in scene.walls for p in (w.a[1], w.b[1])]
        self.camera = Camera.fit((min(xs), max(xs), min(ys), max(ys)), viewport, margin=0.3)
        return self.camera

    # --- static layer ----------------------------------------------------------------------
    def _background(self, scene: Scene, cam: Camera, view: View) -> pygame.Surface:
        """Floor, fixtures and (when on) the model map, composed once per scene/camera/model."""
        ov = view.overlays
        model: tuple[str, int] | None = None
        n = 2 ** len(scene.obstacles)
        if ov.model is not None:
            model = (model_for(scene, view.profile), ov.model % max(n, 1))
        key = (id(scene), cam, model)
        if self._static is not None and self._static_key == key:
            return self._static
        left, top, w, h = cam.viewport
        surf = pygame.Surface((w, h))
        if pygame.display.get_surface() is not None:
            surf = surf.convert()  # the display's pixel format: the per-frame blit is a copy
        surf.fill(self.theme.background)
        shifted = Camera(cam.centre, cam.scale, (0, 0, w, h))
        self._draw_floor(surf, scene, shifted)
        if model is not None:
            k = model[1]
            colour = strategy_colour(k, n, self.theme)
            self.model.draw(surf, shifted, scene, model[0], k, colour)
            self._draw_fixtures(surf, scene, shifted)
            self._draw_model_key(surf, strategy_name(k, len(scene.obstacles)), colour)
        self._static, self._static_key = surf, key
        return surf

    def _draw_model_key(self, surf: pygame.Surface, name: str, colour: Colour) -> None:
        """The colour key of the prior map, top left: P(name) from 0 (white) to 1."""
        th, small = self.theme, self.fonts.small
        x, y, w, h = 14, 12, 150, 12
        a = MAP_ALPHA / 255.0
        for i in range(w):
            c = colour_ramp(np.array(i / (w - 1)), colour)
            mixed = tuple(int(f * (1 - a) + float(v) * a) for f, v in zip(th.floor, c, strict=True))
            pygame.draw.line(surf, mixed, (x + i, y + 18), (x + i, y + 18 + h))
        pygame.draw.rect(surf, th.panel_edge, (x, y + 18, w, h), 1)
        surf.blit(self.fonts.render(small, f"prior P({name} | stick here)", th.text), (x, y))
        for frac, text in ((0.0, "0"), (0.5, "0.5"), (1.0, "1")):
            img = self.fonts.render(small, text, th.text)
            surf.blit(img, (x + frac * w - frac * img.get_width(), y + 20 + h))

    def _draw_floor(self, surf: pygame.Surface, scene: Scene, cam: Camera) -> None:
        th, ws = self.theme, scene.workspace
        x0, y0 = cam.px(ws.x_min, ws.y_max)
        x1, y1 = cam.px(ws.x_max, ws.y_min)
        rect = pygame.Rect(round(x0), round(y0), round(x1 - x0), round(y1 - y0))
        surf.fill(th.floor, rect)
        for gx in np.arange(math.ceil(ws.x_min * 2) / 2, ws.x_max, 0.5):
            a, b = cam.px(gx, ws.y_min), cam.px(gx, ws.y_max)
            pygame.draw.line(surf, th.grid, a, b, 2 if abs(gx - round(gx)) < 1e-9 else 1)
        for gy in np.arange(math.ceil(ws.y_min * 2) / 2, ws.y_max, 0.5):
            a, b = cam.px(ws.x_min, gy), cam.px(ws.x_max, gy)
            pygame.draw.line(surf, th.grid, a, b, 2 if abs(gy - round(gy)) < 1e-9 else 1)
        self._draw_fixtures(surf, scene, cam)
        self._draw_scale_bar(surf, cam)

    def _draw_fixtures(self, surf: pygame.Surface, scene: Scene, cam: Camera) -> None:
        """The workspace edge, walls, obstacles and goal (drawn again above the model map)."""
        th, ws = self.theme, scene.workspace
        x0, y0 = cam.px(ws.x_min, ws.y_max)
        x1, y1 = cam.px(ws.x_max, ws.y_min)
        rect = pygame.Rect(round(x0), round(y0), round(x1 - x0), round(y1 - y0))
        edge = th.wall if ws.walls else th.marking
        pygame.draw.rect(surf, edge, rect.inflate(4, 4), max(3, round(0.03 * cam.scale)))
        for wall in scene.walls:
            draw.line(
                surf, th.wall, cam.px(*wall.a), cam.px(*wall.b), max(cam.length(wall.thickness), 2)
            )
        for ob in scene.obstacles:
            if ob.kind == "circle":
                c = cam.px(*ob.centre)
                draw.disc(surf, th.obstacle, c, cam.length(ob.radius), th.obstacle_edge)
            else:
                draw.polygon(
                    surf, th.obstacle, [cam.px(*p) for p in ob.outline()], th.obstacle_edge
                )
        self._draw_goal(surf, scene, cam)

    def _draw_goal(self, surf: pygame.Surface, scene: Scene, cam: Camera) -> None:
        th = self.theme
        c = cam.px(*scene.goal)
        r = cam.length(scene.goal_radius)
        draw.disc(surf, lerp(th.goal, th.floor, 0.75), c, r)
        draw.ring(surf, th.goal, c, r, 3)
        draw.disc(surf, th.goal, c, max(4.0, 0.15 * r))
        label = self.fonts.render(self.fonts.small, "goal", th.goal)
        surf.blit(label, (c[0] + r + 4, c[1] - label.get_height() // 2))

    def legend_right(self) -> int:
        """The x (px) where the scale bar's "1 m" label ends: what lies at the world view's
        bottom left (0 before `fit`)."""
        if self.camera is None:
            return 0
        label = self.fonts.render(self.fonts.small, "1 m", self.theme.text)
        return int(SCALE_BAR_X + self.camera.length(1.0) + SCALE_LABEL_GAP + label.get_width())

    def _draw_scale_bar(self, surf: pygame.Surface, cam: Camera) -> None:
        th = self.theme
        x, y = SCALE_BAR_X, surf.get_height() - 18
        n = cam.length(1.0)
        pygame.draw.line(surf, th.text, (x, y), (x + n, y), 3)
        for px in (x, x + n):
            pygame.draw.line(surf, th.text, (px, y - 5), (px, y + 5), 2)
        label = self.fonts.render(self.fonts.small, "1 m", th.text)
        surf.blit(label, (x + n + SCALE_LABEL_GAP, y - 7))
        # the map frame: x right, y up (as on the lab floor's plan)
        ox, oy = x + 8, y - 30
        draw.arrow(surf, th.left, (ox, oy), (ox + 28, oy), 2, 7)
        draw.arrow(surf, th.right, (ox, oy), (ox, oy - 28), 2, 7)
        surf.blit(self.fonts.render(self.fonts.small, "x", th.left), (ox + 30, oy - 8))
        surf.blit(self.fonts.render(self.fonts.small, "y", th.right), (ox - 4, oy - 44))

    # --- one frame ------------------------------------------------------------------------
    def draw(self, surf: pygame.Surface, view: View, tick: Tick | None) -> None:
        """Draw the world for `tick` (None: the empty scene) into the camera's viewport."""
        cam = self.camera
        if cam is None:
            raise RuntimeError("WorldRenderer.draw() before fit()")
        scene, ov = view.scene, view.overlays
        left, top, w, h = cam.viewport
        surf.blit(self._background(scene, cam, view), (left, top))
        clip = surf.get_clip()
        surf.set_clip(pygame.Rect(left, top, w, h))
        try:
            if len(view.trail) > 1:
                draw.polyline(
                    surf,
                    lerp(self.theme.stick, self.theme.floor, 0.45),
                    cam.px_array(np.asarray(view.trail)),
                    3,
                )
            if tick is not None:
                info = tick.info
                if ov.planner:
                    draw_planner(surf, cam, self.theme, tick, info, view.plan_dt)
                if ov.belief:  # under the team: the bodies stay visible when they pass
                    draw_belief(surf, cam, self.fonts, self.theme, scene, info)
                self._draw_team(surf, cam, scene, tick)
        finally:
            surf.set_clip(clip)

    def _draw_team(self, surf: pygame.Surface, cam: Camera, scene: Scene, tick: Tick) -> None:
        th, obs = self.theme, tick.obs
        obj = stick_pose_scalar(obs.tf_map_robot, scene.wrist_xy, obs.wrist_yaw, scene.stick_length)
        half = 0.5 * scene.stick_length
        s, c = math.sin(obj[2]), math.cos(obj[2])
        wrist = (obj[0] - half * s, obj[1] + half * c)
        hand = (obj[0] + half * s, obj[1] - half * c)
        hx, hy, hth = obs.tf_map_human
        # the person: body, facing, and the arm to the stick end they hold
        body = cam.px(hx, hy)
        draw.line(surf, th.person_edge, body, cam.px(*hand), max(cam.length(0.05), 3))
        r = scene.person_radius
        draw.disc(surf, th.person, body, cam.length(r), th.person_edge)
        nose = cam.px(hx + 0.75 * r * math.cos(hth), hy + 0.75 * r * math.sin(hth))
        draw.line(surf, th.person_edge, body, nose, max(cam.length(0.04), 3))
        self._draw_robot(surf, cam, obs.tf_map_robot, wrist, scene.base_size)
        draw.line(
            surf, th.stick_edge, cam.px(*wrist), cam.px(*hand), max(cam.length(STICK_WIDTH) + 2, 4)
        )
        draw.line(surf, th.stick, cam.px(*wrist), cam.px(*hand), max(cam.length(STICK_WIDTH), 3))
        draw.disc(surf, th.stick_edge, cam.px(obj[0], obj[1]), max(cam.length(0.025), 3))
        for end in (wrist, hand):
            draw.disc(surf, th.robot_edge, cam.px(*end), max(cam.length(0.022), 3))

    def _draw_robot(
        self,
        surf: pygame.Surface,
        cam: Camera,
        pose: tuple[float, float, float],
        wrist: Point,
        size: tuple[float, float],
    ) -> None:
        th = self.theme
        x, y, a = pose
        c, s = math.cos(a), math.sin(a)

        def to_map(px: float, py: float) -> tuple[float, float]:
            return cam.px(x + c * px - s * py, y + s * px + c * py)

        hl, hw, ch = 0.5 * size[0], 0.5 * size[1], 0.06
        outline = [
            (-hl, -hw),
            (hl - ch, -hw),
            (hl, -hw + ch),
            (hl, hw - ch),
            (hl - ch, hw),
            (-hl, hw),
        ]
        draw.polygon(surf, th.robot, [to_map(*p) for p in outline], th.robot_edge)
        draw.polygon(
            surf,
            th.robot_accent,
            [to_map(hl - 0.03, 0.0), to_map(hl - 0.13, 0.07), to_map(hl - 0.13, -0.07)],
        )
        mast = (-0.02, 0.06)
        draw.polygon(
            surf,
            th.arm,
            [
                to_map(mast[0] + dx, mast[1] + dy)
                for dx, dy in ((-0.04, -0.04), (0.04, -0.04), (0.04, 0.04), (-0.04, 0.04))
            ],
            th.robot_edge,
        )
        draw.line(surf, th.arm, to_map(*mast), cam.px(*wrist), max(cam.length(0.045), 3))
