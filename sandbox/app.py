"""The interactive sandbox: a window, the one event pump, the HUD and the trial lifecycle.

Each frame: pump the events through `InputHub` (and the camera's mouse handling), call
`runner.step()` (once per frame at 60 Hz; less in slow motion; not while paused), draw, flip,
`clock.tick(fps)`. The runner is the same `EpisodeRunner` headless runs use, built by
`sandbox.trial.build_trial`, so every trial is recorded the same way; the app has no control
loop of its own and pacing is its only use of the wall clock.
"""

from __future__ import annotations

import signal
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pygame

from agents.registry import AGENTS
from sandbox import input as inp
from sandbox.ui.camera import Camera
from sandbox.ui.hud import (
    HudState,
    draw_banner,
    draw_caption,
    draw_help,
    draw_notices,
    draw_panel,
)
from sandbox.ui.live import LiveTrial, TrialSettings
from sandbox.ui.render import Overlays, View, WorldRenderer
from sandbox.ui.theme import THEME, Fonts
from sandbox.ui.tour import Page, Tour
from sandbox.ui.tuning import Tuner
from scenes.loader import load_scene

SPEEDS = (1.0, 0.5, 0.25)
NOTICE_FRAMES = 180
PANEL_EVERY = 6  # frames between panel redraws when nothing else changed (10 Hz at 60 FPS)
CAPTION_H = 190  # px under the world view for the tour's captions


@dataclass
class AppOptions:
    """What the app runs and how it shows it (the `play` command's arguments)."""

    scene: str = "lab"
    start: str = "side"
    robot: str = "icmpc"
    human: str = "keyboard"
    seed: int = 0
    max_time: float = 60.0
    record: str | None = "recordings"
    overrides: dict[str, dict[str, Any]] = field(default_factory=dict)
    debug: bool = False
    size: tuple[int, int] = (1280, 800)
    fps: int = 60
    frames: int | None = None  # stop after this many frames
    screenshot: str | None = None  # save the last frame here
    stats: bool = False  # print frame-time figures at the end
    pace: bool = True  # clock.tick(fps); off for benchmarks of the work per frame
    overlays: Overlays = field(default_factory=Overlays)


class App:
    """The sandbox window. Tests build it on the dummy video driver and call `frame()`."""

    def __init__(self, options: AppOptions, *, hub: inp.InputHub | None = None,
                 tour: Tour | None = None) -> None:  # fmt: skip
        self.opts = options
        for module in (pygame.display, pygame.font, pygame.joystick):
            module.init()  # no audio: the sandbox is silent
        flags = pygame.RESIZABLE
        self.screen = pygame.display.set_mode(options.size, flags)
        pygame.display.set_caption("Collaborative transport: IC-MPC sandbox")
        self.fonts = Fonts()
        self.hub = hub or inp.InputHub()
        self.world = WorldRenderer(self.fonts)
        self.scene = load_scene(options.scene)
        self.overlays = options.overlays
        self.tour = tour
        self.tuner = Tuner()
        settings = TrialSettings(options.scene, options.seed, options.max_time, options.record,
                                 options.overrides, options.debug)  # fmt: skip
        self.live = LiveTrial(settings, self.scene, self.hub, self.tuner, options.robot,
                              options.start, options.human)  # fmt: skip
        self.notices: list[tuple[str, int]] = []
        self.clock = pygame.time.Clock()
        self.frame_no = 0
        self.paused, self.step_once, self.help, self.quit = False, False, False, False
        self.speed_i, self._acc, self._done_frames = 0, 0.0, 0
        self.frame_ms: list[float] = []  # wall time of each frame's work, ms
        self.frame_cpu_ms: list[float] = []  # CPU time of this thread in it (load-independent)
        self.period_ms: list[float] = []
        self._drag: tuple[int, int] | None = None
        self._full_until = 0
        self._last_cam: Camera | None = None
        self._layout()
        if tour is not None:
            self._apply_page(tour.page)
        else:
            self.start_trial()

    # --- layout -------------------------------------------------------------------------
    def _layout(self) -> None:
        self._full_until = self.frame_no + 2
        w, h = self.screen.get_size()
        pw = max(300, min(400, w // 3))
        cap = CAPTION_H if self.tour is not None and not self.tour.finished else 0
        self.world_rect = pygame.Rect(0, 0, w - pw, h - cap)
        self.caption_rect = pygame.Rect(0, h - cap, w - pw, cap)
        self.panel_rect = pygame.Rect(w - pw, 0, pw, h)
        self.world.fit(self.scene, tuple(self.world_rect))  # type: ignore[arg-type]

    # --- trials -------------------------------------------------------------------------
    def start_trial(self, robot: str | None = None, start: str | None = None,
                    human: str | None = None) -> None:  # fmt: skip
        """End the current trial (recorded as aborted) and start a new one."""
        self.live.begin(robot, start, human)
        self._done_frames, self._acc = 0, 0.0
        self._full_until = self.frame_no + 2

    # --- actions ------------------------------------------------------------------------
    def notify(self, text: str) -> None:
        """Show a short message for a few seconds."""
        self.notices.append((text, self.frame_no + NOTICE_FRAMES))

    def do(self, action: str) -> None:
        """Carry out one action of the key map."""
        ov = self.overlays
        self._full_until = self.frame_no + 2  # the panel or the overlays change
        if action == inp.QUIT:
            if self.help:
                self.help = False
            else:
                self.quit = True
        elif action == inp.HELP:
            self.help = not self.help
        elif action == inp.PAUSE:
            self.paused = not self.paused
        elif action == inp.STEP:
            self.paused, self.step_once = True, True
        elif action == inp.RESET:
            self.start_trial()
        elif action == inp.NEXT_START:
            self.notify(self.live.next_start())
            self._done_frames, self._acc = 0, 0.0
        elif action in (inp.NEXT_ROBOT, inp.PREV_ROBOT):
            for note in self.live.next_robot(1 if action == inp.NEXT_ROBOT else -1):
                self.notify(note)
            self._done_frames, self._acc = 0, 0.0
        elif action == inp.SLOWMO:
            self.speed_i = (self.speed_i + 1) % len(SPEEDS)
        elif ov.apply(action, 2 ** len(self.scene.obstacles)):
            pass
        elif action == inp.TUNE_NEXT:
            self.tuner.next()
            self.overlays.tuning = True
        elif action in (inp.TUNE_UP, inp.TUNE_DOWN):
            self.notify(self.tuner.nudge(self.live.agent, 1 if action == inp.TUNE_UP else -1))
        elif action == inp.TUNE_RESET:
            self.notify(self.tuner.reset(self.live.agent, self.live.defaults))
        elif action == inp.SCREENSHOT:
            self.notify(f"saved {self.save_screenshot()}")
        elif action in (inp.ADVANCE, inp.BACK):
            self._tour_step(action)

    def _tour_step(self, action: str) -> None:
        if self.tour is None or self.tour.finished:
            if action == inp.ADVANCE and self.live.done:
                self.start_trial()
            return
        moved = self.tour.advance() if action == inp.ADVANCE else self.tour.back()
        if moved:
            self._apply_page(self.tour.page)
        elif self.tour.finished:
            self._layout()  # the caption is gone: the world gets the whole height

    def _apply_page(self, page: Page) -> None:
        ov = self.overlays
        ov.belief, ov.planner, ov.model = page.belief, page.planner, page.model
        self.speed_i = SPEEDS.index(page.slowmo) if page.slowmo in SPEEDS else 0
        self.paused = False
        self.start_trial(robot=page.robot, start=page.start, human=page.human)

    def save_screenshot(self, path: str | None = None) -> str:
        """Save the current frame as PNG (default: next to the recordings)."""
        if path is None:
            folder = Path(self.opts.record or ".")
            folder.mkdir(parents=True, exist_ok=True)
            path = str(folder / f"screenshot_{time.strftime('%Y%m%d-%H%M%S')}.png")
        pygame.image.save(self.screen, path)
        return path

    # --- events -------------------------------------------------------------------------
    def handle_event(self, event: pygame.event.Event) -> None:
        """The one event handler: window and mouse here, everything else through the hub."""
        et = event.type
        if et in (pygame.VIDEORESIZE, pygame.WINDOWSIZECHANGED):
            self._layout()
            return
        if et == pygame.MOUSEWHEEL and self.world.camera is not None:
            about = self.world.camera.metres(*pygame.mouse.get_pos())
            self.world.camera = self.world.camera.zoomed(1.1**event.y, about)
            return
        if et == pygame.MOUSEBUTTONDOWN and event.button in (1, 3):
            self._drag = event.pos
        elif et == pygame.MOUSEBUTTONUP:
            self._drag = None
        elif et == pygame.MOUSEMOTION and self._drag is not None and self.world.camera:
            dx, dy = event.pos[0] - self._drag[0], event.pos[1] - self._drag[1]
            self.world.camera = self.world.camera.panned(dx, dy)
            self._drag = event.pos
            return
        if et == pygame.KEYDOWN and event.key == pygame.K_HOME:
            self._layout()
        for action in self.hub.handle(event):
            self.do(action)
        for msg in self.hub.messages:
            self.notify(msg)
        self.hub.messages.clear()

    # --- the frame ----------------------------------------------------------------------
    def frame(self) -> bool:
        """Pump events, advance the trial, draw and flip once; False when the app should quit."""
        t0, c0 = time.perf_counter(), time.thread_time()
        for event in pygame.event.get():
            self.handle_event(event)
        if self.quit:
            return False
        self._simulate()
        full = self._needs_full_frame()
        self.draw(panel=full or self.frame_no % PANEL_EVERY == 0)
        self._present(full)
        self.frame_ms.append(1e3 * (time.perf_counter() - t0))
        self.frame_cpu_ms.append(1e3 * (time.thread_time() - c0))
        self.frame_no += 1
        return True

    def _simulate(self) -> None:
        runner = self.live.runner
        if runner is None:
            return
        if runner.done:
            self._done_frames += 1
            page = self.tour.page if self.tour is not None and not self.tour.finished else None
            if page is not None and page.loop and self._done_frames > 2 * self.opts.fps:
                self.start_trial()
            return
        if self.paused:
            if self.step_once:
                self.live.advance()
            self.step_once = False
            return
        self._acc += SPEEDS[self.speed_i] * runner.driver.tick_hz / self.opts.fps
        while self._acc >= 1.0 - 1e-9 and not runner.done:
            self._acc -= 1.0
            self.live.advance()

    def _needs_full_frame(self) -> bool:
        cam = self.world.camera
        full = (self._full_until > self.frame_no or self.help or bool(self.notices)
                or cam != self._last_cam or self.live.done)  # fmt: skip
        self._last_cam = cam
        return full

    def _present(self, full: bool) -> None:
        """Send the frame to the display: everything when something besides the team changed,
        else the workspace (with a margin for rollouts) and, at 10 Hz, the panel. On X11 this
        halves what the X server copies per frame."""
        if full:
            pygame.display.flip()
            return
        cam, ws = self.world.camera, self.scene.workspace
        assert cam is not None
        m = 0.6  # m around the workspace where plans and the person may be drawn
        x0, y0 = cam.px(ws.x_min - m, ws.y_max + m)
        x1, y1 = cam.px(ws.x_max + m, ws.y_min - m)
        rects = [pygame.Rect(int(x0), int(y0), int(x1 - x0) + 1, int(y1 - y0) + 1).clip(
            self.world_rect)]  # fmt: skip
        if self.frame_no % PANEL_EVERY == 0:
            rects.append(self.panel_rect)
        pygame.display.update(rects)

    def draw(self, panel: bool = True) -> None:
        """Draw the world, the panel (unless `panel` is False) and whatever sits on top."""
        live = self.live
        view = View(self.scene, self.overlays, live.trail, live.profile, live.plan_dt)
        self.world.draw(self.screen, view, live.tick)
        info = live.tick.info if live.tick is not None else {}
        if panel:
            draw_panel(self.screen, self.panel_rect, self.fonts, self._hud(), info, live.trace,
                       self.overlays)  # fmt: skip
        if live.runner is not None and live.runner.outcome is not None:
            hint = "R: again   N: next start   C: next controller"
            draw_banner(self.screen, self.world_rect, self.fonts, live.runner.outcome, hint)
        if self.tour is not None and not self.tour.finished:
            p = self.tour.page
            foot = "Enter: next page   Page Up: back   H: keys   Esc: quit"
            self.screen.fill(THEME.background, self.caption_rect)
            draw_caption(self.screen, self.caption_rect, self.fonts, p.title, p.body, foot)
        self.notices = [(t, end) for t, end in self.notices if end > self.frame_no]
        draw_notices(self.screen, self.world_rect, self.fonts, [t for t, _ in self.notices])
        if self.help:
            rows = [(b.label, b.help) for b in self.hub.bindings] + list(inp.MOVE_HELP)
            draw_help(self.screen, self.fonts, rows)

    def _hud(self) -> HudState:
        live, tick = self.live, self.live.tick
        state = "finished" if live.done else ("paused" if self.paused else "running")
        speed = SPEEDS[self.speed_i]
        t = tick.t if tick is not None else 0.0
        status = f"{state}   t = {t:5.1f} s" + ("" if speed == 1 else f"   slow motion {speed:g}x")
        if tick is not None and "grasp_force" in tick.truth:
            f = np.asarray(tick.truth["grasp_force"], dtype=float)
            status += f"   pull {float(np.max(f)):3.0f} N"
        title = {"icmpc": "IC-MPC", "vanilla": "Vanilla-MPC", "icmpc:paper": "IC-MPC (paper)"}
        return HudState(
            title=title.get(live.robot, live.robot),
            subtitle=f"{self.scene.name}, start {live.start}, trial {live.trial_no}",
            status=status,
            person=self.hub.person_source if live.interactive else live.human,
            tuning=self.tuner.rows(live.agent),
            trials=live.trials,
            frame_ms=float(np.median(self.frame_ms[-60:])) if self.frame_ms else None,
        )

    # --- the loop -----------------------------------------------------------------------
    def run(self) -> int:
        """Frames until quit (or `frames`), paced at `fps`; the trial is closed on every exit."""
        _terminate_as_interrupt()
        try:
            while self.opts.frames is None or self.frame_no < self.opts.frames:
                if not self.frame():
                    break
                if self.opts.pace:
                    self.period_ms.append(float(self.clock.tick(self.opts.fps)))
            if self.opts.screenshot:
                Path(self.opts.screenshot).parent.mkdir(parents=True, exist_ok=True)
                pygame.image.save(self.screen, self.opts.screenshot)
        except KeyboardInterrupt:
            self.live.discard("aborted", "interrupted (Ctrl-C)")
        except BaseException as exc:
            self.live.discard("error", f"{type(exc).__name__}: {exc}")
            raise
        finally:
            if self.opts.stats:
                print(frame_stats(self.frame_ms, self.period_ms))
            self.close()
        return 0

    def close(self) -> None:
        """End the trial (recorded as aborted if it was running) and close the window."""
        self.live.discard("aborted", "window closed")
        pygame.quit()


def _terminate_as_interrupt() -> None:
    """SIGTERM (a closed terminal, `kill`) ends the app like Ctrl-C: the recording is closed."""

    def handler(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, handler)


def frame_stats(work_ms: list[float], period_ms: list[float]) -> str:
    """Median and p99 of the work per frame (and of the paced period), ms."""
    if not work_ms:
        return "no frames"
    w = np.asarray(work_ms[1:] or work_ms)  # the first frame pays for caches
    text = (f"frames {len(work_ms)}: work per frame median {np.median(w):.2f} ms, "
            f"p99 {np.percentile(w, 99):.2f} ms, max {w.max():.2f} ms")  # fmt: skip
    if period_ms:
        p = np.asarray(period_ms[1:] or period_ms)
        text += f"; frame period median {np.median(p):.1f} ms, p99 {np.percentile(p, 99):.1f} ms"
    return text


def run_default() -> int:
    """`python main.py` with a display: the lab scene with IC-MPC (else `straight`)."""
    robot = "icmpc" if "icmpc" in AGENTS else "straight"
    return App(AppOptions(robot=robot)).run()
