"""The app driven by synthetic pygame events on SDL's dummy video driver."""

from __future__ import annotations

import json
import os
from pathlib import Path

os.environ["SDL_VIDEODRIVER"] = "dummy"
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import numpy as np  # noqa: E402
import pygame  # noqa: E402
import pytest  # noqa: E402

from agents.spec import TrialSpec  # noqa: E402
from sandbox import input as inp  # noqa: E402
from sandbox.app import App, AppOptions  # noqa: E402
from sandbox.cli import main  # noqa: E402
from sandbox.ui.render import Overlays  # noqa: E402
from tests.test_input import FakeJoystick, added, axis, removed  # noqa: E402


def make_app(tmp_path: Path, overlays: Overlays | None = None, **trial: object) -> App:
    """The app on a first trial of `trial` fields (the keyboard walking the person)."""
    hub = inp.InputHub(joystick_factory=FakeJoystick)
    spec = TrialSpec(human="keyboard", out=str(tmp_path), **trial)  # type: ignore[arg-type]
    opts = AppOptions(spec, pace=False, overlays=overlays or Overlays())
    return App(opts, hub=hub)


@pytest.fixture
def app_factory(tmp_path: Path):  # type: ignore[no-untyped-def]
    apps: list[App] = []

    def build(**kw: object) -> App:
        app = make_app(tmp_path, **kw)
        apps.append(app)
        return app

    yield build
    for app in apps:
        app.close()


def press(k: int, up: bool = False) -> None:
    pygame.event.post(pygame.event.Event(pygame.KEYUP if up else pygame.KEYDOWN, key=k, mod=0))


def frames(app: App, n: int) -> None:
    for _ in range(n):
        assert app.frame()


def start(app: App) -> None:
    """Space: the waiting trial starts."""
    assert app.live.waiting
    press(pygame.K_SPACE)
    frames(app, 1)
    assert not app.live.waiting


def human_xy(app: App) -> np.ndarray:
    assert app.live.tick is not None
    return np.array(app.live.tick.obs.tf_map_human[:2])


def screen(app: App) -> np.ndarray:
    app.draw()
    return pygame.surfarray.array3d(app.screen).astype(int)


def run_dirs(root: Path) -> list[Path]:
    """Run directories in the order they were created."""
    dirs = [p for p in root.iterdir() if (p / "meta.json").exists()]
    return sorted(dirs, key=lambda p: json.loads((p / "meta.json").read_text())["created"])


def test_the_person_walks_with_the_keys(app_factory) -> None:  # type: ignore[no-untyped-def]
    app = app_factory(robot="stop")
    frames(app, 2)
    still = human_xy(app)
    frames(app, 30)
    assert np.linalg.norm(human_xy(app) - still) < 0.02  # nobody pressed anything
    press(pygame.K_s)
    frames(app, 60)
    moved = human_xy(app) - still
    assert moved[1] < -0.2  # S walks toward -y (down the screen)
    press(pygame.K_s, up=True)
    frames(app, 60)  # the body slows down under its bounded drive force
    here = human_xy(app)
    frames(app, 30)
    assert np.linalg.norm(human_xy(app) - here) < 0.02  # and then stands


def test_controller_switch_starts_a_new_recorded_trial(app_factory, tmp_path) -> None:  # type: ignore[no-untyped-def]
    app = app_factory(robot="straight")
    start(app)
    frames(app, 5)
    assert app.live.cycle[:3] == ["straight", "icmpc", "vanilla"]
    press(pygame.K_c)
    frames(app, 1)
    start(app)
    frames(app, 5)
    assert app.live.robot == "icmpc" and app.live.trial_no == 2
    assert app.live.tick is not None and "posterior" in app.live.tick.info
    first, second = run_dirs(tmp_path)[:2]
    meta = json.loads((first / "meta.json").read_text())
    assert meta["robot"]["spec"] == "straight" and meta["outcome"]["kind"] == "aborted"
    assert json.loads((second / "meta.json").read_text())["robot"]["spec"] == "icmpc"
    press(pygame.K_c)
    pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_LSHIFT, mod=0))
    press(pygame.K_c)  # Shift+C goes back
    frames(app, 1)
    assert app.live.robot == "icmpc" and app.live.trial_no == 4


def test_pause_single_step_and_slow_motion(app_factory) -> None:  # type: ignore[no-untyped-def]
    app = app_factory(robot="stop")
    start(app)
    frames(app, 3)
    press(pygame.K_SPACE)
    frames(app, 1)
    i = app.live.tick.i
    frames(app, 10)
    assert app.live.tick.i == i
    press(pygame.K_PERIOD)
    frames(app, 3)
    assert app.live.tick.i == i + 1
    press(pygame.K_SPACE)
    press(pygame.K_z)  # 1/2 x
    frames(app, 1)
    i = app.live.tick.i
    frames(app, 20)
    assert app.live.tick.i - i == 10


def test_reset_and_next_start(app_factory, tmp_path) -> None:  # type: ignore[no-untyped-def]
    app = app_factory(robot="stop")
    start(app)
    frames(app, 10)
    press(pygame.K_SPACE)  # paused
    frames(app, 1)
    press(pygame.K_n)
    frames(app, 1)
    assert app.live.start == "behind" and app.live.trial_no == 2 and app.live.tick.i == 0
    assert app.live.waiting and not app.paused and app.state().startswith("waiting")
    start(app)
    press(pygame.K_SPACE)  # paused again: R clears it
    frames(app, 1)
    press(pygame.K_r)
    frames(app, 1)
    assert app.live.start == "behind" and app.live.trial_no == 3 and not app.paused
    frames(app, 30)  # nobody moves: the trial waits, nothing simulated, nothing recorded
    assert app.live.waiting and app.live.tick.i == 0
    assert len(run_dirs(tmp_path)) == 2


def test_each_overlay_draws_where_it_should(app_factory) -> None:  # type: ignore[no-untyped-def]
    app = app_factory(robot="icmpc", overlays=Overlays(False, False, None, False))
    start(app)
    frames(app, 8)
    app.paused = True
    cam, info = app.world.camera, app.live.tick.info
    base = screen(app)

    app.do(inp.PLANNER)
    diff = np.abs(screen(app) - base).sum(-1) > 0
    plan_px = cam.px_array(np.asarray(info["plan_xy"])).astype(int)
    x, y = plan_px[-1]
    assert diff[x - 3 : x + 4, y - 3 : y + 4].any(), "the plan's end is not drawn"
    app.do(inp.PLANNER)

    app.do(inp.BELIEF)
    diff = np.abs(screen(app) - base).sum(-1) > 0
    ox, oy = (int(v) for v in cam.px(0.5 + 0.3, 0.0))  # beside the box, its LEFT (+x) side
    assert diff[ox - 5 : ox + 6, oy - 5 : oy + 6].any(), "no belief marker beside the box"
    assert diff[app.panel_rect.x :, :].any(), "no belief in the panel"
    app.do(inp.BELIEF)

    app.do(inp.MODEL)
    diff = np.abs(screen(app) - base).sum(-1) > 0
    ws = app.scene.workspace
    x0, y0 = (int(v) for v in cam.px(ws.x_min, ws.y_max))
    x1, y1 = (int(v) for v in cam.px(ws.x_max, ws.y_min))
    assert diff[x0:x1, y0:y1].mean() > 0.3, "the prior map does not cover the workspace"
    left_map = screen(app)
    app.do(inp.MODEL)  # the RIGHT strategy's map differs
    assert app.overlays.model == 1 and (np.abs(screen(app) - left_map).sum(-1) > 0).mean() > 0.1
    app.do(inp.MODEL)
    assert app.overlays.model is None

    app.do(inp.TUNING)
    diff = np.abs(screen(app) - base).sum(-1) > 0
    assert diff[app.panel_rect.x :, :].any() and not diff[: app.panel_rect.x, :].any()


def test_help_lists_every_key(app_factory) -> None:  # type: ignore[no-untyped-def]
    app = app_factory(robot="stop")
    frames(app, 1)
    base = screen(app)
    press(pygame.K_h)
    frames(app, 1)
    assert app.help
    cx, cy = app.screen.get_rect().center
    assert (np.abs(screen(app) - base).sum(-1) > 0)[
        cx - 200 : cx + 200, cy - 100 : cy + 100
    ].mean() > 0.05
    press(pygame.K_ESCAPE)  # closes the help, does not quit
    assert app.frame() and not app.help


def test_an_unplugged_pad_falls_back_to_the_keyboard(app_factory) -> None:  # type: ignore[no-untyped-def]
    app = app_factory(robot="stop")
    frames(app, 2)
    start = human_xy(app)
    pygame.event.post(added(0))
    pygame.event.post(axis(100, 1, 1.0))  # stick pulled back: walk toward -y
    frames(app, 40)
    assert app.hub.person_pad is not None
    assert human_xy(app)[1] < start[1] - 0.2
    pygame.event.post(removed(100))
    frames(app, 20)
    assert app.hub.person_pad is None and "keyboard" in app.hub.person_source
    here = human_xy(app)
    press(pygame.K_w)
    frames(app, 90)  # the body first has to stop coasting toward -y
    assert human_xy(app)[1] > here[1] + 0.1
    assert any("removed" in text for text, _ in app.notices)


def test_teleop_drives_the_robot_with_ijkl(app_factory) -> None:  # type: ignore[no-untyped-def]
    app = app_factory(robot="teleop")
    frames(app, 2)
    r0 = np.array(app.live.tick.obs.tf_map_robot)
    press(pygame.K_i)
    frames(app, 90)
    r1 = np.array(app.live.tick.obs.tf_map_robot)
    heading = np.array([np.cos(r0[2]), np.sin(r0[2])])
    assert (r1[:2] - r0[:2]) @ heading > 0.05


def test_live_tuning_changes_the_planner_and_is_recorded(app_factory, tmp_path) -> None:  # type: ignore[no-untyped-def]
    app = app_factory(robot="icmpc")
    start(app)
    frames(app, 2)
    press(pygame.K_EQUALS)  # w_ent + 0.25
    press(pygame.K_t)
    press(pygame.K_t)
    press(pygame.K_t)  # samples
    press(pygame.K_MINUS)  # K / 2
    frames(app, 8)
    cfg = app.live.agent.config
    assert cfg.w_ent == pytest.approx(1.25) and cfg.samples == 50
    assert app.live.agent.inner.mppi.K == 50
    press(pygame.K_r)  # the tuning carries over to the next trial
    frames(app, 1)
    start(app)
    frames(app, 2)
    assert app.live.agent.config.w_ent == pytest.approx(1.25)
    app.close()
    first, second = run_dirs(tmp_path)[:2]
    rows = [json.loads(line) for line in (first / "ticks.jsonl").read_text().splitlines()]
    tuned = [r["agent"] for r in rows if any(k.startswith("tune_") for k in r.get("agent", {}))]
    assert len(tuned) == 1  # recorded once, at the plan where the change took effect
    assert tuned[0]["tune_w_ent"] == pytest.approx(1.25) and tuned[0]["tune_samples"] == 50
    for run in (first, second):  # the re-simulation applies them at the same plan
        assert main(["check", str(run)]) == 0


def test_vanilla_keeps_its_entropy_weight_at_zero(app_factory) -> None:  # type: ignore[no-untyped-def]
    app = app_factory(robot="vanilla")
    frames(app, 1)
    press(pygame.K_EQUALS)
    frames(app, 1)
    assert app.live.agent.config.w_ent == 0.0
    assert any("Vanilla" in text for text, _ in app.notices)


def test_the_outcome_appears_and_is_logged(app_factory) -> None:  # type: ignore[no-untyped-def]
    app = app_factory(robot="stop", max_time=0.25)
    start(app)
    frames(app, 20)
    assert app.live.runner.done and app.live.runner.outcome.kind == "timeout"
    assert app.live.trials and "timeout" in app.live.trials[-1][0] and not app.live.trials[-1][1]
    top = screen(app)[app.world_rect.centerx - 50 : app.world_rect.centerx + 50, 20:60]
    red = (top[..., 0] > 150) & (top[..., 1] < 90)
    assert red.mean() > 0.3, "no outcome banner"


def test_play_screenshot_is_not_blank(tmp_path: Path) -> None:
    from sandbox.cli import main

    shot = tmp_path / "shot.png"
    code = main(
        [
            "play",
            "--frames",
            "20",
            "--screenshot",
            str(shot),
            "--robot",
            "straight",
            "--record",
            str(tmp_path / "rec"),
            "--stats",
        ]
    )
    assert code == 0 and shot.exists()
    img = pygame.surfarray.array3d(pygame.image.load(str(shot))).reshape(-1, 3)
    assert len(np.unique(img, axis=0)) > 50 and img.std() > 20
    assert not (tmp_path / "rec").exists()  # nobody moved: the trial waited, unrecorded


def test_bad_start_is_a_one_line_error(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    from sandbox.cli import main

    assert main(["play", "--frames", "2", "--start", "nowhere", "--no-record"]) == 2
    assert "nowhere" in capsys.readouterr().err


def test_the_tour_turns_pages_and_hands_over_the_controls(tmp_path: Path) -> None:
    from sandbox.ui.tour import PAGES, Tour

    app = App(AppOptions(TrialSpec(human="keyboard", out=str(tmp_path)), pace=False), tour=Tour())
    try:
        frames(app, 3)
        assert app.live.human == PAGES[0].human and app.world_rect.h < app.screen.get_height()
        press(pygame.K_RETURN)
        frames(app, 3)
        assert app.tour.index == 1 and app.overlays.model == PAGES[1].model == 0
        press(pygame.K_PAGEUP)
        frames(app, 1)
        assert app.tour.index == 0
        for _ in range(len(PAGES) - 1):
            press(pygame.K_RETURN)
            frames(app, 1)
        assert app.tour.index == len(PAGES) - 1 and app.live.human == "keyboard"
        assert app.live.robot == PAGES[-1].robot
        press(pygame.K_RETURN)  # closes the last caption: the viewer has the controls
        frames(app, 1)
        assert app.tour.finished and app.world_rect.h == app.screen.get_height()
        here = human_xy(app)
        press(pygame.K_s)
        frames(app, 60)
        assert human_xy(app)[1] < here[1] - 0.1
    finally:
        app.close()


MONKEY_KEYS = [
    pygame.K_w,
    pygame.K_a,
    pygame.K_s,
    pygame.K_d,
    pygame.K_UP,
    pygame.K_LEFT,
    pygame.K_1,
    pygame.K_2,
    pygame.K_3,
    pygame.K_4,
    pygame.K_t,
    pygame.K_PLUS,
    pygame.K_MINUS,
    pygame.K_c,
    pygame.K_n,
    pygame.K_r,
    pygame.K_SPACE,
    pygame.K_PERIOD,
    pygame.K_z,
    pygame.K_h,
    pygame.K_TAB,
    pygame.K_F1,
    pygame.K_i,
    pygame.K_j,
    pygame.K_RETURN,
    pygame.K_BACKSPACE,
    pygame.K_0,
    pygame.K_9,
]


@pytest.mark.parametrize(("scene", "robot"), [("lab", "icmpc"), ("two_obstacles", "icmpc:paper")])
def test_random_keys_and_clicks_never_break_the_app(app_factory, scene: str, robot: str) -> None:  # type: ignore[no-untyped-def]
    import random

    rnd = random.Random(7)
    app = app_factory(scene=scene, robot=robot)
    for _ in range(300):  # every key the app knows, pressed and released at random, with the mouse
        for _ in range(rnd.randint(0, 3)):
            kind = rnd.choice([pygame.KEYDOWN, pygame.KEYUP])
            pygame.event.post(pygame.event.Event(kind, key=rnd.choice(MONKEY_KEYS), mod=0))
        if rnd.random() < 0.05:
            pos = (rnd.randint(0, 1279), rnd.randint(0, 799))
            pygame.event.post(pygame.event.Event(pygame.MOUSEBUTTONDOWN, button=1, pos=pos))
            pygame.event.post(pygame.event.Event(pygame.MOUSEWHEEL, x=0, y=1, flipped=False))
        assert app.frame()
    assert app.live.tick is not None  # still running a trial


def test_help_pauses_and_the_state_is_always_on_screen(app_factory) -> None:  # type: ignore[no-untyped-def]
    app = app_factory(robot="stop")
    frames(app, 3)
    assert app.state() == "waiting: walk or press Space" and app.live.tick.i == 0
    start(app)
    frames(app, 5)
    assert app.state() == "running"
    press(pygame.K_h)
    frames(app, 1)
    i = app.live.tick.i
    frames(app, 10)
    assert app.live.tick.i == i and app.state() == "paused while the help is open"
    press(pygame.K_ESCAPE)  # closes the help: the trial goes on
    frames(app, 5)
    assert app.live.tick.i > i and app.state() == "running"
