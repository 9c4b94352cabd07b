"""Replay: a recording read back as ticks, shown in a window with transport keys, and written
to a video."""

from __future__ import annotations

import os
from pathlib import Path

os.environ["SDL_VIDEODRIVER"] = "dummy"
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import numpy as np  # noqa: E402
import pygame  # noqa: E402
import pytest  # noqa: E402

from agents.recording import load_recording  # noqa: E402
from agents.spec import TrialSpec  # noqa: E402
from agents.types import HumanCommand, Observation  # noqa: E402
from sandbox.replay import ReplayTrack  # noqa: E402
from sandbox.trial import build_trial  # noqa: E402
from scenes.loader import load_scene  # noqa: E402
from scenes.recorded import scene_from_record  # noqa: E402


class Walker:
    """A person walking at a constant velocity (toward the goal, veering to +x)."""

    name = "walker"
    config = None

    def reset(self, scene, start, rng) -> None:  # type: ignore[no-untyped-def]
        pass

    def read(self, obs: Observation) -> HumanCommand:
        return HumanCommand(0.12, -0.3)


def record(root: Path, debug: bool, max_time: float = 2.0) -> Path:
    spec = TrialSpec(
        robot="icmpc",
        human="walker",
        max_time=max_time,
        out=str(root),
        debug=debug,
        name=f"debug{int(debug)}",
    )
    runner = build_trial(spec, human=Walker())
    runner.run()
    return Path(str(runner.recorder.path))  # type: ignore[union-attr]


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[bool, Path]:
    root = tmp_path_factory.mktemp("runs")
    return {False: record(root, False), True: record(root, True)}


def test_the_scene_comes_back_from_meta(runs: dict[bool, Path]) -> None:
    rec = load_recording(runs[False])
    assert scene_from_record(rec.meta) == load_scene("lab")


def test_ticks_rebuild_the_recorded_run(runs: dict[bool, Path]) -> None:
    rec = load_recording(runs[False])
    track = ReplayTrack(rec)
    assert track.n == len(rec.t) and track.robot == "icmpc"
    for i in (0, 7, track.n - 1):
        tick = track.tick(i)
        assert tick.obs.as_row() == pytest.approx(rec.obs[i].tolist())
        assert (tick.robot_cmd.v, tick.robot_cmd.omega) == tuple(rec.robot_cmd[i])
    last = track.tick(track.n - 1)
    assert last.outcome is not None and last.outcome.kind == rec.outcome.kind
    info = track.tick(5).info  # between plans: the decision of tick 4 holds
    assert info["strategies"] == ("LEFT", "RIGHT")
    assert sum(info["posterior"]) == pytest.approx(1.0)
    assert np.asarray(info["plan_xy"]).shape == (15, 2)
    assert "rollouts_xy" not in info  # only with --debug
    assert track.index_at(1.0) == int(np.searchsorted(rec.t, 1.0, side="right") - 1)
    trail = track.trail(track.n - 1)
    assert trail.shape[1] == 2 and np.all(np.isfinite(trail))
    t, h = track.entropy_window(track.n - 1)
    assert len(t) == len(h) > 5 and np.all((h >= 0) & (h <= 1))


def test_debug_runs_carry_the_rollouts(runs: dict[bool, Path]) -> None:
    track = ReplayTrack(load_recording(runs[True]))
    ro = np.asarray(track.tick(8).info["rollouts_xy"])
    assert ro.ndim == 3 and ro.shape[1:] == (15, 2)


def test_the_replay_window_pauses_steps_and_seeks(runs: dict[bool, Path]) -> None:
    from sandbox.ui.replay_view import ReplayApp

    track = ReplayTrack(load_recording(runs[False]))
    app = ReplayApp(track, (1000, 700))
    try:
        for _ in range(10):
            assert app.frame()
        assert app.t == pytest.approx(10 / 60)
        post = lambda k: pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=k, mod=0))  # noqa: E731
        post(pygame.K_SPACE)
        assert app.frame() and not app.playing
        t = app.t
        post(pygame.K_PERIOD)
        app.frame()
        assert app.t == pytest.approx(t + 1 / 60, abs=1e-6)
        post(pygame.K_END)
        app.frame()
        assert app.t == pytest.approx(track.duration)
        post(pygame.K_HOME)
        post(pygame.K_RIGHTBRACKET)
        app.frame()
        assert app.t == 0.0 and app.speed_i == 4
        x = app.painter.timeline.centerx
        y = app.painter.timeline.centery
        pygame.event.post(pygame.event.Event(pygame.MOUSEBUTTONDOWN, button=1, pos=(x, y)))
        app.frame()
        assert app.t == pytest.approx(track.duration / 2, rel=0.05)
        post(pygame.K_ESCAPE)
        assert not app.frame()
    finally:
        pygame.quit()


def test_gif_video_is_written(runs: dict[bool, Path], tmp_path: Path) -> None:
    from PIL import Image

    from sandbox.ui.replay_view import write_video

    track = ReplayTrack(load_recording(runs[True]))
    out = tmp_path / "run.gif"
    n = write_video(track, str(out), (640, 480), fps=5.0)
    with Image.open(out) as im:
        # Pillow merges the identical frames that hold the outcome at the end
        assert n - 5 <= im.n_frames <= n and im.size == (640, 480)
        im.seek(n // 2)
        frame = np.asarray(im.convert("RGB"))
    assert frame.std() > 20  # a picture, not a blank frame


def test_mp4_video_is_written_when_ffmpeg_is_there(runs: dict[bool, Path], tmp_path: Path) -> None:
    from sandbox.ui.replay_view import ffmpeg_exe, write_video

    if ffmpeg_exe() is None:
        pytest.skip("no ffmpeg (pip install 'cotransport[video]')")
    out = tmp_path / "run.mp4"
    n = write_video(ReplayTrack(load_recording(runs[False])), str(out), (640, 480), fps=10.0)
    assert n > 20 and out.stat().st_size > 1000
    # ffmpeg that cannot write its file stops reading: its own reason is reported, no traceback
    bad = tmp_path / "a folder.mp4"
    bad.mkdir()
    with pytest.raises(RuntimeError, match="ffmpeg failed writing .*a folder.mp4"):
        write_video(ReplayTrack(load_recording(runs[False])), str(bad), (640, 480), fps=10.0)


def test_replay_command_errors_are_one_line(runs: dict[bool, Path], tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    from sandbox.cli import main

    (tmp_path / "a file").write_text("keep me\n")
    for video in ("x.gif", "x.mp4"):
        blocked = tmp_path / "a file" / video  # a file where the folder would be
        assert main(["replay", str(runs[False]), "--video", str(blocked)]) == 2
        assert "cannot make the folder" in capsys.readouterr().err
    assert (tmp_path / "a file").read_text() == "keep me\n"
    made = tmp_path / "new" / "folder" / "x.gif"  # missing folders are made
    assert main(["replay", str(runs[False]), "--video", str(made), "--fps", "2"]) == 0
    assert made.stat().st_size > 0

    assert main(["replay", str(tmp_path / "missing"), "--video", "x.gif"]) == 2
    assert "run directory" in capsys.readouterr().err
    (tmp_path / "empty").mkdir()
    assert main(["replay", str(tmp_path / "empty"), "--video", "x.gif"]) == 2
