"""What each key of the sandbox window does: `do(app, action)` for every action of the key map
(pause, step, reset, next start or controller, slow motion, the overlays, live tuning, the
screenshot, the tour's pages) and the tour's paging (`tour_step`, `apply_page`: a page's
overlays, speed, comparison robot and trial). `App.do` is `do`."""

from __future__ import annotations

from typing import TYPE_CHECKING

from sandbox import input as inp
from sandbox.ui.compare import Twin
from sandbox.ui.tour import Page

if TYPE_CHECKING:
    from sandbox.app import App

SPEEDS = (1.0, 0.5, 0.25)  # the slow-motion key's speeds, x real time


def do(app: App, action: str) -> None:
    """Carry out one action of the key map (`sandbox.input`) on `app`."""
    ov = app.overlays
    app.presenter.invalidate(app.frame_no)  # the panel or the overlays change
    if action == inp.QUIT:
        if app.help:
            app.help = False
        else:
            app.quit = True
    elif action == inp.HELP:
        app.help = not app.help
    elif action == inp.PAUSE:
        if app.live.waiting:
            app.go()
        else:
            app.paused = not app.paused
    elif action == inp.STEP:
        app.go()
        app.paused, app.step_once = True, True
    elif action == inp.RESET:
        app.start_trial()
    elif action == inp.NEXT_START:
        app.notify(app.live.next_start())
        if app.twin is not None:
            app.twin.begin(app.live.start, app.live.human)
        app.new_trial()
    elif action in (inp.NEXT_ROBOT, inp.PREV_ROBOT) and app.twin is not None:
        app.notify("this page compares two controllers: C works on the other pages")
    elif action in (inp.NEXT_ROBOT, inp.PREV_ROBOT):
        for note in app.live.next_robot(1 if action == inp.NEXT_ROBOT else -1):
            app.notify(note)
        app.new_trial()
    elif action == inp.SLOWMO:
        app.speed_i = (app.speed_i + 1) % len(SPEEDS)
    elif ov.apply(action, 2 ** len(app.scene.obstacles)):
        pass
    elif action == inp.TUNE_NEXT:
        app.tuner.next()
        app.overlays.tuning = True
    elif action in (inp.TUNE_UP, inp.TUNE_DOWN):
        app.notify(app.tuner.nudge(app.live.agent, 1 if action == inp.TUNE_UP else -1))
    elif action == inp.TUNE_RESET:
        app.notify(app.tuner.reset(app.live.agent, app.live.defaults))
    elif action == inp.SCREENSHOT:
        app.notify(f"saved {app.save_screenshot()}")
    elif action in (inp.ADVANCE, inp.BACK):
        tour_step(app, action)


def tour_step(app: App, action: str) -> None:
    """Enter / Page Up: the tour's next or previous page (past the last: the tour ends and the
    world view gets the whole height); outside the tour, Enter starts a finished trial again."""
    if app.tour is None or app.tour.finished:
        if action == inp.ADVANCE and app.live.done:
            app.start_trial()
        return
    moved = app.tour.advance() if action == inp.ADVANCE else app.tour.back()
    if moved:
        apply_page(app, app.tour.page)
    elif app.tour.finished:
        app.layout()  # the caption is gone: the world gets the whole height


def apply_page(app: App, page: Page) -> None:
    """Show a page of the tour: its overlays and speed, its comparison's second robot (made or
    closed), the layout, and its trial."""
    ov = app.overlays
    ov.belief, ov.planner, ov.model = page.belief, page.planner, page.model
    ov.tuning = page.tuning
    app.speed_i = SPEEDS.index(page.slowmo) if page.slowmo in SPEEDS else 0
    if app.twin is not None and app.twin.robot != page.compare:
        app.twin.close()
        app.twin = None
    if page.compare is not None and app.twin is None:
        app.twin = Twin(app.opts.trial, app.scene, app.hub, app.fonts, page.compare)
    app.layout()
    app.start_trial(robot=page.robot, start=page.start, human=page.human)
