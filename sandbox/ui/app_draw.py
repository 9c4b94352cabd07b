"""What the sandbox window draws each frame over and beside its world view(s): the side panel
(or the comparison page's two-column panel), the comparison page's titles and banners, the start
card, paused strip or outcome banner of the trial, the tour's caption, the notices and the help.
`App.draw` is `draw_frame`; the state it shows is the app's."""

from __future__ import annotations

from typing import TYPE_CHECKING

from sandbox import input as inp
from sandbox.ui.app_actions import SPEEDS
from sandbox.ui.cards import (
    draw_banner,
    draw_caption,
    draw_help,
    draw_notices,
    draw_start_card,
    draw_strip,
)
from sandbox.ui.compare import FIRST_COLOUR, SECOND_COLOUR, Side, draw_compare_panel, draw_title
from sandbox.ui.hud import draw_panel
from sandbox.ui.live import TITLES, start_card
from sandbox.ui.render import View
from sandbox.ui.theme import THEME

if TYPE_CHECKING:
    from sandbox.app import App

PLAY_AGAIN = "R: again   N: next start   C: next controller"
TOUR_FOOT = (
    "Space: run / pause   .: step   Z: slow motion   R: restart the page   "
    "Enter: next page   Page Up: back   H: keys"
)


def draw_frame(app: App, panel: bool = True) -> None:
    """Draw `app`'s world view(s), the panel (unless `panel` is False) and whatever sits on top:
    the comparison page's titles or the state card, strip or banner, the tour's caption, the
    notices and the help."""
    live = app.live
    worlds = [app.world] + ([app.twin.world] if app.twin is not None else [])
    for world, trial in zip(worlds, app.lives, strict=True):
        view = View(app.scene, app.overlays, trial.trail, trial.profile, trial.plan_dt)
        world.draw(app.screen, view, trial.tick)
    info = live.tick.info if live.tick is not None else {}
    if panel and app.twin is not None:
        sides = [Side(live, FIRST_COLOUR), Side(app.twin.live, SECOND_COLOUR)]
        draw_compare_panel(app.screen, app.panel_rect, app.fonts, app.state(), sides)
    elif panel:
        hud = live.hud_state(app.state(), SPEEDS[app.speed_i], app.times.recent_median())
        draw_panel(app.screen, app.panel_rect, app.fonts, hud, info, live.trace, app.overlays)
    if app.twin is not None:
        _draw_halves(app)
    else:
        _draw_state(app)
    if app.touring:
        assert app.tour is not None
        p = app.tour.page
        app.screen.fill(THEME.background, app.caption_rect)
        draw_caption(app.screen, app.caption_rect, app.fonts, p.title, p.body, TOUR_FOOT)
    app.notices = [(t, end) for t, end in app.notices if end > app.frame_no]
    card = app.live.waiting and not app.touring and app.twin is None
    shown = [] if card else [t for t, _ in app.notices]  # the start card says it all
    clear = app.world.legend_right()  # the scale bar stays readable
    app.notice_rects = draw_notices(app.screen, app.world_rect, app.fonts, shown, clear_right=clear)
    if app.help:
        rows = [(b.label, b.help) for b in app.hub.bindings] + list(inp.MOVE_HELP)
        draw_help(app.screen, app.fonts, rows)


def _draw_halves(app: App) -> None:
    """The comparison page: each robot's name, and its outcome banner, over its half."""
    colours = (FIRST_COLOUR, SECOND_COLOUR)
    for area, trial, colour in zip(app.view_rects, app.lives, colours, strict=True):
        outcome = trial.runner.outcome if trial.runner is not None else None
        if outcome is not None:
            detail = None if outcome.success else trial.explain_outcome()
            hint = "R: restart the page"
            draw_banner(app.screen, area, app.fonts, outcome, hint, detail=detail)
        draw_title(app.screen, area, app.fonts, TITLES.get(trial.robot, trial.robot), colour)
    text = ""
    if app.live.waiting:
        text = "Space: run both   .: one step"
    elif (app.paused or app.help) and not all(t.done for t in app.lives):
        text = "Paused   Space: resume   .: one step"
    if text:  # below the halves' titles
        draw_strip(app.screen, app.world_rect, app.fonts, text, top=False)


def _draw_state(app: App) -> None:
    """The start card of a waiting trial, the paused strip, or the outcome banner."""
    live, area = app.live, app.world_rect
    outcome = live.runner.outcome if live.runner is not None else None
    if outcome is not None:
        hint = "R: restart the page   Enter: next page" if app.touring else PLAY_AGAIN
        detail = None if outcome.success else live.explain_outcome()
        draw_banner(app.screen, area, app.fonts, outcome, hint, detail=detail)
    elif live.waiting and app.touring:
        text = "Walk or press Space" if live.interactive else "Space: run this page"
        draw_strip(app.screen, area, app.fonts, f"{text}   .: one step")
    elif live.waiting:
        title, lines = start_card(live, app.scene)
        top = True
        if live.tick is not None and app.world.camera is not None:
            _, y = app.world.camera.px(*live.tick.obs.tf_map_robot[:2])
            top = y > area.centery  # the card goes where the team is not
        draw_start_card(app.screen, area, app.fonts, title, lines, top=top)
    elif app.paused or app.help:
        draw_strip(app.screen, area, app.fonts, "Paused   Space: resume   .: one step")
