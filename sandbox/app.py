"""The interactive sandbox: a window, the one event pump, the HUD and the trial lifecycle.

Each frame: pump the events through `InputHub` (and the camera's mouse handling), call
`runner.step()` (once per frame at 60 Hz; less in slow motion; not while paused, while the help
is open or while the trial waits for its person), draw, flip, `clock.tick(fps)`. A trial with
the keyboard or a pad walking the person, and every page of the tour, waits at its start
(nothing simulated, nothing recorded) until the person's first move or Space; the state
(waiting, running, paused, finished and why) is always on screen. The runner is the same
`EpisodeRunner` headless runs use, built by `sandbox.trial.build_trial`, so every trial is
recorded the same way; the app has no control loop of its own and pacing is its only use of
the wall clock. What reaches the display each frame, the frame times and screenshots are
`sandbox.ui.frames`; what each key does (and the tour's paging) is `sandbox.ui.app_actions`;
what each frame draws over and beside the world view is `sandbox.ui.app_draw`.
"""

from __future__ import annotations

import signal
import threading
from dataclasses import dataclass, field
from typing import Any

import pygame

from agents.registry import AGENTS
from agents.spec import TrialSpec
from sandbox import input as inp
from sandbox.ui import app_actions
from sandbox.ui.app_actions import SPEEDS
from sandbox.ui.app_draw import draw_frame
from sandbox.ui.camera import CameraMouse
from sandbox.ui.compare import Twin, split
from sandbox.ui.frames import (
    PANEL_EVERY,
    FramePacer,
    FrameTimes,
    Presenter,
    frame_stats,
    save_png,
)
from sandbox.ui.live import TITLES, LiveTrial, event_text
from sandbox.ui.render import Overlays, WorldRenderer
from sandbox.ui.theme import Fonts
from sandbox.ui.tour import Tour
from sandbox.ui.tuning import Tuner
from scenes.loader import load_scene

__all__ = [
    "App",
    "AppOptions",
    "run_default",
    "frame_stats",
    "SPEEDS",
    "NOTICE_FRAMES",
    "PANEL_EVERY",
    "CAPTION_H",
]

NOTICE_FRAMES = 180
CAPTION_H = 190  # px under the world view for the tour's captions


@dataclass
class AppOptions:
    """What the app runs and how it shows it (the `play` command's arguments).

    `trial` is the first trial (its robot, start and person change with C, N and the demo's
    pages; the rest is shared by every trial of the window); `trial.out` is where they are
    recorded (None: nowhere).
    """

    trial: TrialSpec = field(default_factory=lambda: TrialSpec(human="keyboard"))
    size: tuple[int, int] = (1280, 800)
    fps: int = 60
    frames: int | None = None  # stop after this many frames
    screenshot: str | None = None  # save the last frame here
    stats: bool = False  # print frame-time figures at the end
    pace: bool = True  # clock.tick(fps); off for benchmarks of the work per frame
    overlays: Overlays = field(default_factory=Overlays)


class App:
    """The sandbox window. Tests build it on the dummy video driver and call `frame()`."""

    def __init__(
        self, options: AppOptions, *, hub: inp.InputHub | None = None, tour: Tour | None = None
    ) -> None:
        self.opts = options
        for module in (pygame.display, pygame.font, pygame.joystick):
            module.init()  # no audio: the sandbox is silent
        flags = pygame.RESIZABLE
        self.screen = pygame.display.set_mode(options.size, flags)
        pygame.display.set_caption("Collaborative transport: IC-MPC sandbox")
        self.fonts = Fonts()
        self.hub = hub or inp.InputHub()
        self.world = WorldRenderer(self.fonts)
        self.scene = load_scene(options.trial.scene)
        self.overlays = options.overlays
        self.tour = tour
        self.tuner = Tuner()
        self.live = LiveTrial(options.trial, self.scene, self.hub, self.tuner)
        self.twin: Twin | None = None  # the second robot of the tour's comparison page
        self.notices: list[tuple[str, int]] = []
        self.notice_rects: list[pygame.Rect] = []  # where this frame drew them
        self.pacer = FramePacer(options.fps, pace=options.pace)
        self.frame_no = 0
        self.paused, self.step_once, self.help, self.quit = False, False, False, False
        self.speed_i, self._acc = 0, 0.0
        self.times = FrameTimes()
        self.times.period_ms = self.pacer.period_ms
        self.presenter = Presenter()
        self.mouse = CameraMouse()
        self.layout()
        if tour is not None:
            app_actions.apply_page(self, tour.page)
        else:
            self.start_trial()

    @property
    def frame_ms(self) -> list[float]:
        """Wall time of each frame's work, ms."""
        return self.times.work_ms

    @property
    def frame_cpu_ms(self) -> list[float]:
        """CPU time of this thread in each frame's work, ms (independent of the machine's load)."""
        return self.times.cpu_ms

    @property
    def period_ms(self) -> list[float]:
        """The paced period of each frame, ms."""
        return self.times.period_ms

    # --- layout -------------------------------------------------------------------------
    def layout(self) -> None:
        """Place the world view(s), the tour's caption and the panel in the window and fit the
        cameras to them (at the start, after a resize or Home, when a page changes)."""
        self.presenter.invalidate(self.frame_no)
        w, h = self.screen.get_size()
        pw = max(300, min(400, w // 3))
        cap = CAPTION_H if self.tour is not None and not self.tour.finished else 0
        self.world_rect = pygame.Rect(0, 0, w - pw, h - cap)
        self.caption_rect = pygame.Rect(0, h - cap, w - pw, cap)
        self.panel_rect = pygame.Rect(w - pw, 0, pw, h)
        self.view_rects = [self.world_rect]
        if self.twin is not None:
            self.view_rects = list(split(self.world_rect))
            self.twin.world.fit(self.scene, tuple(self.view_rects[1]))  # type: ignore[arg-type]
        self.world.fit(self.scene, tuple(self.view_rects[0]))  # type: ignore[arg-type]

    # --- trials -------------------------------------------------------------------------
    def start_trial(
        self, robot: str | None = None, start: str | None = None, human: str | None = None
    ) -> None:
        """End the current trial (recorded as aborted) and start a new one, waiting for its
        person (an interactive one, or any on a page of the tour)."""
        self.live.begin(robot, start, human, wait=True if self.touring else None)
        if self.twin is not None:
            self.twin.begin(self.live.start, self.live.human)
        self.new_trial()

    @property
    def lives(self) -> list[LiveTrial]:
        """The trials on screen: the app's, and the comparison page's second."""
        return [self.live] + ([self.twin.live] if self.twin is not None else [])

    def go(self) -> None:
        """Start the waiting trials together."""
        for live in self.lives:
            live.go()

    def new_trial(self) -> None:
        """A new trial starts unpaused, at the page's speed, from its first tick."""
        self.paused, self.step_once = False, False
        self._acc = 0.0
        self.presenter.invalidate(self.frame_no)

    @property
    def touring(self) -> bool:
        """True while a page of the tour is showing."""
        return self.tour is not None and not self.tour.finished

    def state(self) -> str:
        """What the trial is doing, for the panel: waiting, running, paused, finished."""
        live = self.live
        if live.runner is None:
            return "no trial"
        o = live.runner.outcome
        if self.twin is not None and all(t.done for t in self.lives):
            return "finished: R restarts the page"
        if o is not None and self.twin is None:
            return f"finished: goal in {o.t:.1f} s" if o.success else f"finished: {o.kind}"
        if live.waiting:
            return "waiting: walk or press Space" if live.interactive else "ready: Space runs"
        if self.help:
            return "paused while the help is open"
        return "paused" if self.paused else "running"

    def _moved(self) -> bool:
        """True when the person (or the teleoperating second person) asks to move."""
        c = self.hub.human_command()
        if self.live.interactive and (c.vx != 0.0 or c.vy != 0.0):
            return True
        r = self.hub.robot_command()
        return self.live.robot.startswith("teleop") and (r.v != 0.0 or r.omega != 0.0)

    # --- actions ------------------------------------------------------------------------
    def notify(self, text: str) -> None:
        """Show a short message for a few seconds."""
        self.notices.append((text, self.frame_no + NOTICE_FRAMES))

    def do(self, action: str) -> None:
        """Carry out one action of the key map (`sandbox.ui.app_actions.do`)."""
        app_actions.do(self, action)

    def save_screenshot(self, path: str | None = None) -> str:
        """Save the current frame as PNG (default: next to the recordings); the path written."""
        return save_png(self.screen, path, self.opts.trial.out)

    # --- events -------------------------------------------------------------------------
    def handle_event(self, event: pygame.event.Event) -> None:
        """The one event handler: window and mouse here, everything else through the hub."""
        et = event.type
        if et in (pygame.VIDEORESIZE, pygame.WINDOWSIZECHANGED):
            self.layout()
            return
        self.world.camera, used = self.mouse.handle(event, self.world.camera)
        if used:
            return
        if et == pygame.KEYDOWN and event.key == pygame.K_HOME:
            self.layout()
        for action in self.hub.handle(event):
            self.do(action)
        for msg in self.hub.messages:
            self.notify(msg)
        self.hub.messages.clear()

    # --- the frame ----------------------------------------------------------------------
    def frame(self) -> bool:
        """Pump events, advance the trial, draw and flip once; False when the app should quit."""
        self.times.begin()
        for event in pygame.event.get():
            self.handle_event(event)
        if self.quit:
            return False
        self._simulate()
        busy = self.help or self.live.done or self.twin is not None
        full = self.presenter.needs_full(self.frame_no, self.world.camera, busy)
        self.draw(panel=full or self.presenter.panel_due(self.frame_no))
        self.presenter.present(
            full,
            self.frame_no,
            self.world.camera,
            self.scene.workspace,
            self.world_rect,
            self.panel_rect,
            self.notice_rects,
        )
        self.times.end()
        self.frame_no += 1
        return True

    def _simulate(self) -> None:
        runner = self.live.runner
        if runner is None or self.help or all(live.done for live in self.lives):
            return
        if self.live.waiting:
            if not self._moved():
                return
            self.go()
        if self.paused:
            if self.step_once:
                self._advance()
            self.step_once = False
            return
        self._acc += SPEEDS[self.speed_i] * runner.driver.tick_hz / self.opts.fps
        while self._acc >= 1.0 - 1e-9 and not all(live.done for live in self.lives):
            self._acc -= 1.0
            self._advance()

    def _advance(self) -> None:
        """One tick of every trial on screen, then their safety, geofence and wrist events
        as notices."""
        for live in self.lives:
            live.advance()
            name = TITLES.get(live.robot, live.robot) if self.twin is not None else ""
            for e in live.events:
                self.notify(f"{name}: {event_text(e)}" if name else event_text(e))
            live.events.clear()

    def draw(self, panel: bool = True) -> None:
        """Draw the world, the panel (unless `panel` is False) and whatever sits on top
        (`sandbox.ui.app_draw.draw_frame`)."""
        draw_frame(self, panel)

    # --- the loop -----------------------------------------------------------------------
    def run(self) -> int:
        """Frames until quit (or `frames`), paced at `fps`; the trial is closed on every exit."""
        _terminate_as_interrupt()
        try:
            self.pacer.run(self.frame, self.opts.frames)
            if self.opts.screenshot:
                save_png(self.screen, self.opts.screenshot)
        except KeyboardInterrupt:
            for live in self.lives:
                live.discard("aborted", "interrupted (Ctrl-C)")
        except BaseException as exc:
            for live in self.lives:
                live.discard("error", f"{type(exc).__name__}: {exc}")
            raise
        finally:
            if self.opts.stats:
                print(self.times.summary())
            self.close()
        return 0

    def close(self) -> None:
        """End the trial (recorded as aborted if it was running) and close the window."""
        for live in self.lives:
            live.discard("aborted", "window closed")
        pygame.quit()


def _terminate_as_interrupt() -> None:
    """SIGTERM (a closed terminal, `kill`) ends the app like Ctrl-C: the recording is closed."""

    def handler(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, handler)


def run_default() -> int:
    """`python main.py` with a display: the lab scene with IC-MPC (else `straight`)."""
    robot = "icmpc" if "icmpc" in AGENTS else "straight"
    return App(AppOptions(TrialSpec(robot=robot, human="keyboard"))).run()
