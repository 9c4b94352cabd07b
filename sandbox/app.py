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
`sandbox.ui.frames`.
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
from sandbox.ui.camera import CameraMouse
from sandbox.ui.compare import (
    FIRST_COLOUR,
    SECOND_COLOUR,
    Side,
    Twin,
    draw_compare_panel,
    draw_title,
    split,
)
from sandbox.ui.frames import (
    PANEL_EVERY,
    FramePacer,
    FrameTimes,
    Presenter,
    frame_stats,
    save_png,
)
from sandbox.ui.hud import (
    draw_banner,
    draw_caption,
    draw_help,
    draw_notices,
    draw_panel,
    draw_start_card,
    draw_strip,
)
from sandbox.ui.live import TITLES, LiveTrial, event_text, start_card
from sandbox.ui.render import Overlays, View, WorldRenderer
from sandbox.ui.theme import THEME, Fonts
from sandbox.ui.tour import Page, Tour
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

SPEEDS = (1.0, 0.5, 0.25)
PLAY_AGAIN = "R: again   N: next start   C: next controller"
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
        self._notice_rects: list[pygame.Rect] = []  # where this frame drew them
        self.pacer = FramePacer(options.fps, pace=options.pace)
        self.frame_no = 0
        self.paused, self.step_once, self.help, self.quit = False, False, False, False
        self.speed_i, self._acc = 0, 0.0
        self.times = FrameTimes()
        self.times.period_ms = self.pacer.period_ms
        self.presenter = Presenter()
        self.mouse = CameraMouse()
        self._layout()
        if tour is not None:
            self._apply_page(tour.page)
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
    def _layout(self) -> None:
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
        self._new_trial()

    @property
    def lives(self) -> list[LiveTrial]:
        """The trials on screen: the app's, and the comparison page's second."""
        return [self.live] + ([self.twin.live] if self.twin is not None else [])

    def _go(self) -> None:
        """Start the waiting trials together."""
        for live in self.lives:
            live.go()

    def _new_trial(self) -> None:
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
        """Carry out one action of the key map."""
        ov = self.overlays
        self.presenter.invalidate(self.frame_no)  # the panel or the overlays change
        if action == inp.QUIT:
            if self.help:
                self.help = False
            else:
                self.quit = True
        elif action == inp.HELP:
            self.help = not self.help
        elif action == inp.PAUSE:
            if self.live.waiting:
                self._go()
            else:
                self.paused = not self.paused
        elif action == inp.STEP:
            self._go()
            self.paused, self.step_once = True, True
        elif action == inp.RESET:
            self.start_trial()
        elif action == inp.NEXT_START:
            self.notify(self.live.next_start())
            if self.twin is not None:
                self.twin.begin(self.live.start, self.live.human)
            self._new_trial()
        elif action in (inp.NEXT_ROBOT, inp.PREV_ROBOT) and self.twin is not None:
            self.notify("this page compares two controllers: C works on the other pages")
        elif action in (inp.NEXT_ROBOT, inp.PREV_ROBOT):
            for note in self.live.next_robot(1 if action == inp.NEXT_ROBOT else -1):
                self.notify(note)
            self._new_trial()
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
        ov.tuning = page.tuning
        self.speed_i = SPEEDS.index(page.slowmo) if page.slowmo in SPEEDS else 0
        if self.twin is not None and self.twin.robot != page.compare:
            self.twin.close()
            self.twin = None
        if page.compare is not None and self.twin is None:
            self.twin = Twin(self.opts.trial, self.scene, self.hub, self.fonts, page.compare)
        self._layout()
        self.start_trial(robot=page.robot, start=page.start, human=page.human)

    def save_screenshot(self, path: str | None = None) -> str:
        """Save the current frame as PNG (default: next to the recordings); the path written."""
        return save_png(self.screen, path, self.opts.trial.out)

    # --- events -------------------------------------------------------------------------
    def handle_event(self, event: pygame.event.Event) -> None:
        """The one event handler: window and mouse here, everything else through the hub."""
        et = event.type
        if et in (pygame.VIDEORESIZE, pygame.WINDOWSIZECHANGED):
            self._layout()
            return
        self.world.camera, used = self.mouse.handle(event, self.world.camera)
        if used:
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
            self._notice_rects,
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
            self._go()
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
        """Draw the world, the panel (unless `panel` is False) and whatever sits on top."""
        live = self.live
        worlds = [self.world] + ([self.twin.world] if self.twin is not None else [])
        for world, trial in zip(worlds, self.lives, strict=True):
            view = View(self.scene, self.overlays, trial.trail, trial.profile, trial.plan_dt)
            world.draw(self.screen, view, trial.tick)
        info = live.tick.info if live.tick is not None else {}
        if panel and self.twin is not None:
            sides = [Side(live, FIRST_COLOUR), Side(self.twin.live, SECOND_COLOUR)]
            draw_compare_panel(self.screen, self.panel_rect, self.fonts, self.state(), sides)
        elif panel:
            hud = live.hud_state(self.state(), SPEEDS[self.speed_i], self.times.recent_median())
            draw_panel(
                self.screen, self.panel_rect, self.fonts, hud, info, live.trace, self.overlays
            )
        if self.twin is not None:
            self._draw_halves()
        else:
            self._draw_state()
        if self.touring:
            assert self.tour is not None
            p = self.tour.page
            foot = (
                "Space: run / pause   .: step   Z: slow motion   R: restart the page   "
                "Enter: next page   Page Up: back   H: keys"
            )
            self.screen.fill(THEME.background, self.caption_rect)
            draw_caption(self.screen, self.caption_rect, self.fonts, p.title, p.body, foot)
        self.notices = [(t, end) for t, end in self.notices if end > self.frame_no]
        card = self.live.waiting and not self.touring and self.twin is None
        shown = [] if card else [t for t, _ in self.notices]  # the start card says it all
        self._notice_rects = draw_notices(self.screen, self.world_rect, self.fonts, shown)
        if self.help:
            rows = [(b.label, b.help) for b in self.hub.bindings] + list(inp.MOVE_HELP)
            draw_help(self.screen, self.fonts, rows)

    def _draw_halves(self) -> None:
        """The comparison page: each robot's name, and its outcome banner, over its half."""
        colours = (FIRST_COLOUR, SECOND_COLOUR)
        for area, trial, colour in zip(self.view_rects, self.lives, colours, strict=True):
            outcome = trial.runner.outcome if trial.runner is not None else None
            if outcome is not None:
                detail = None if outcome.success else trial.explain_outcome()
                hint = "R: restart the page"
                draw_banner(self.screen, area, self.fonts, outcome, hint, detail=detail)
            draw_title(self.screen, area, self.fonts, TITLES.get(trial.robot, trial.robot), colour)
        text = ""
        if self.live.waiting:
            text = "Space: run both   .: one step"
        elif (self.paused or self.help) and not all(t.done for t in self.lives):
            text = "Paused   Space: resume   .: one step"
        if text:  # below the halves' titles
            draw_strip(self.screen, self.world_rect, self.fonts, text, top=False)

    def _draw_state(self) -> None:
        """The start card of a waiting trial, the paused strip, or the outcome banner."""
        live, area = self.live, self.world_rect
        outcome = live.runner.outcome if live.runner is not None else None
        if outcome is not None:
            hint = "R: restart the page   Enter: next page" if self.touring else PLAY_AGAIN
            detail = None if outcome.success else live.explain_outcome()
            draw_banner(self.screen, area, self.fonts, outcome, hint, detail=detail)
        elif live.waiting and self.touring:
            text = "Walk or press Space" if live.interactive else "Space: run this page"
            draw_strip(self.screen, area, self.fonts, f"{text}   .: one step")
        elif live.waiting:
            title, lines = start_card(live, self.scene)
            top = True
            if live.tick is not None and self.world.camera is not None:
                _, y = self.world.camera.px(*live.tick.obs.tf_map_robot[:2])
                top = y > area.centery  # the card goes where the team is not
            draw_start_card(self.screen, area, self.fonts, title, lines, top=top)
        elif self.paused or self.help:
            draw_strip(self.screen, area, self.fonts, "Paused   Space: resume   .: one step")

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
