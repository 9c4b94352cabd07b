"""Replay of a recording: a window with pause, step, scrub and speed, and the same overlays as
the live sandbox; or, without a window, a video (.mp4 through imageio-ffmpeg or an `ffmpeg` on
the PATH, .gif through Pillow)."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pygame

from sandbox import input as inp
from sandbox.replay import ReplayTrack
from sandbox.ui import draw
from sandbox.ui.cards import draw_banner, draw_help
from sandbox.ui.frames import FramePacer
from sandbox.ui.hud import EntropyTrace, HudState, draw_panel
from sandbox.ui.render import Overlays, View, WorldRenderer
from sandbox.ui.theme import THEME, Fonts
from sandbox.ui.tuning import KNOBS

SPEEDS = (0.125, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0)
TIMELINE_H = 36


class ReplayPainter:
    """Draws tick `i` of a track (world, panel, timeline) onto a surface of a given size."""

    def __init__(self, track: ReplayTrack, size: tuple[int, int]) -> None:
        self.track = track
        self.fonts = Fonts()
        self.world = WorldRenderer(self.fonts)
        self.layout(size)

    def layout(self, size: tuple[int, int]) -> None:
        """Fit the world view and the panel into `size` px."""
        w, h = size
        pw = max(300, min(400, w // 3))
        self.world_rect = pygame.Rect(0, 0, w - pw, h - TIMELINE_H)
        self.panel_rect = pygame.Rect(w - pw, 0, pw, h)
        self.timeline = pygame.Rect(12, h - TIMELINE_H + 8, w - pw - 24, TIMELINE_H - 16)
        self.world.fit(self.track.scene, tuple(self.world_rect))  # type: ignore[arg-type]

    def paint(self, surf: pygame.Surface, i: int, overlays: Overlays, status: str) -> None:
        """The whole frame for tick `i`."""
        tr = self.track
        tick = tr.tick(i)
        view = View(tr.scene, overlays, tr.trail(i), tr.profile, tr.plan_dt)
        surf.fill(THEME.background, pygame.Rect(0, 0, self.panel_rect.x, surf.get_height()))
        self.world.draw(surf, view, tick)
        trace = EntropyTrace()
        for t, h in zip(*tr.entropy_window(i), strict=True):
            trace.add(float(t), float(h))
        hud = HudState(
            title=f"replay: {tr.robot}",
            subtitle=f"{tr.rec.path.name}",
            status=status,
            person=tr.person,
            tuning=[
                (k.label, k.text(float(tick.info[f"tune_{k.field}"])), False)
                for k in KNOBS
                if f"tune_{k.field}" in tick.info
            ],
        )
        draw_panel(surf, self.panel_rect, self.fonts, hud, tick.info, trace, overlays)
        if tick.outcome is not None:
            draw_banner(surf, self.world_rect, self.fonts, tick.outcome, "Home: from the start")
        self._timeline(surf, i)

    def _timeline(self, surf: pygame.Surface, i: int) -> None:
        r, tr = self.timeline, self.track
        draw.rounded_panel(surf, r, (255, 255, 255), THEME.panel_edge, 6)
        frac = tr.t[i] / max(tr.duration, 1e-9)
        fill = pygame.Rect(r.x, r.y, max(int(r.w * frac), 2), r.h)
        pygame.draw.rect(surf, THEME.left, fill, border_radius=6)
        text = f"{tr.t[i]:6.2f} / {tr.duration:.2f} s"
        img = self.fonts.render(self.fonts.small, text, THEME.text)
        surf.blit(img, (r.right - img.get_width() - 8, r.centery - img.get_height() // 2))

    def seek_fraction(self, x: int) -> float:
        """Time (s) under the pixel column `x` of the timeline."""
        r = self.timeline
        return float(np.clip((x - r.x) / max(r.w, 1), 0.0, 1.0)) * self.track.duration


class ReplayApp:
    """The replay window; `frame()` is one paced frame, as in the live app."""

    def __init__(
        self,
        track: ReplayTrack,
        size: tuple[int, int] = (1280, 800),
        fps: int = 60,
        overlays: Overlays | None = None,
    ) -> None:
        for module in (pygame.display, pygame.font, pygame.joystick):
            module.init()  # no audio: the sandbox is silent
        self.screen = pygame.display.set_mode(size, pygame.RESIZABLE)
        pygame.display.set_caption(f"Replay: {track.rec.path.name}")
        self.track, self.fps = track, fps
        self.painter = ReplayPainter(track, size)
        self.hub = inp.InputHub(bindings=inp.REPLAY_BINDINGS)
        self.overlays = overlays or Overlays(model=None)
        self.t, self.playing, self.speed_i, self.help, self.quit = 0.0, True, 3, False, False
        self._scrub = False

    def do(self, action: str) -> None:
        """One action of the replay key map."""
        tr, ov = self.track, self.overlays
        shift = bool(self.hub.held & {pygame.K_LSHIFT, pygame.K_RSHIFT})
        i = tr.index_at(self.t + 1e-9)  # the tick shown (robust to float sums)
        if action == inp.QUIT:
            self.help, self.quit = False, not self.help
        elif action == inp.HELP:
            self.help = not self.help
        elif action == inp.PAUSE:
            self.playing = not self.playing
            if self.playing and self.t >= tr.duration:
                self.t = 0.0
        elif action in (inp.STEP, inp.STEP_BACK):
            self.playing = False
            j = min(max(i + (1 if action == inp.STEP else -1), 0), tr.n - 1)
            self.t = float(tr.t[j])
        elif action in (inp.SEEK_FWD, inp.SEEK_BACK):
            step = (10.0 if shift else 1.0) * (1 if action == inp.SEEK_FWD else -1)
            self.t = float(np.clip(self.t + step, 0.0, tr.duration))
        elif action == inp.HOME:
            self.t = 0.0
        elif action == inp.END:
            self.t = tr.duration
        elif action in (inp.SPEED_UP, inp.SPEED_DOWN):
            d = 1 if action == inp.SPEED_UP else -1
            self.speed_i = int(np.clip(self.speed_i + d, 0, len(SPEEDS) - 1))
        elif ov.apply(action, 2 ** len(tr.scene.obstacles), tuning=False):
            pass
        elif action == inp.SCREENSHOT:
            pygame.image.save(self.screen, str(tr.rec.path / f"frame_{i:06d}.png"))

    def handle_event(self, event: pygame.event.Event) -> None:
        """Mouse on the timeline scrubs; everything else goes through the hub."""
        et = event.type
        if et in (pygame.VIDEORESIZE, pygame.WINDOWSIZECHANGED):
            self.painter.layout(self.screen.get_size())
            return
        on_bar = et == pygame.MOUSEBUTTONDOWN and event.button == 1
        if on_bar and self.painter.timeline.inflate(0, 16).collidepoint(event.pos):
            self._scrub = True
        if et == pygame.MOUSEBUTTONUP:
            self._scrub = False
        if self._scrub and et in (pygame.MOUSEBUTTONDOWN, pygame.MOUSEMOTION):
            self.t = self.painter.seek_fraction(event.pos[0])
            return
        for action in self.hub.handle(event):
            self.do(action)

    def frame(self) -> bool:
        """Events, advance the playback clock by one frame of recording time, draw, flip."""
        for event in pygame.event.get():
            self.handle_event(event)
        if self.quit:
            return False
        if self.playing:
            self.t = min(self.t + SPEEDS[self.speed_i] / self.fps, self.track.duration)
            if self.t >= self.track.duration:
                self.playing = False
        i = self.track.index_at(self.t + 1e-9)
        speed = SPEEDS[self.speed_i]
        state = "playing" if self.playing else "paused"
        self.painter.paint(self.screen, i, self.overlays, f"{state}   speed {speed:g}x   tick {i}")
        if self.help:
            rows = [(b.label, b.help) for b in self.hub.bindings]
            rows.append(("Mouse on the timeline", "click or drag to scrub"))
            draw_help(self.screen, self.painter.fonts, rows)
        pygame.display.flip()
        return True

    def run(self, frames: int | None = None) -> int:
        """Until Esc or `frames` frames."""
        try:
            FramePacer(self.fps).run(self.frame, frames)
        finally:
            pygame.quit()
        return 0


def video_frames(
    track: ReplayTrack,
    size: tuple[int, int],
    fps: float,
    speed: float = 1.0,
    overlays: Overlays | None = None,
) -> Iterator[pygame.Surface]:
    """Surfaces of the recording at `fps` frames per second of video, `speed` x real time."""
    pygame.font.init()
    painter = ReplayPainter(track, size)
    surf = pygame.Surface(size)
    ov = overlays or Overlays(model=None)
    n = int(np.floor(track.duration * fps / speed)) + 1
    for k in range(n):
        i = track.index_at(k * speed / fps + 1e-9)
        painter.paint(surf, i, ov, f"t = {track.t[i]:5.1f} s   speed {speed:g}x")
        yield surf
    for _ in range(int(fps)):  # hold the last frame (the outcome) for a second
        yield surf


def write_video(
    track: ReplayTrack,
    path: str,
    size: tuple[int, int] = (1280, 800),
    fps: float | None = None,
    speed: float = 1.0,
    overlays: Overlays | None = None,
) -> int:
    """Write the replay to `path` (.mp4 or .gif); returns the number of frames written."""
    suffix = Path(path).suffix.lower()
    folder = Path(path).parent
    try:  # missing folders are made, as for recordings and screenshots
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        raise ValueError(f"--video {path}: cannot make the folder {folder}") from None
    if suffix == ".gif":
        return _write_gif(track, path, size, fps or 12.0, speed, overlays)
    if suffix not in (".mp4", ".mkv", ".webm", ".mov"):
        raise ValueError(f"--video: expected a .mp4 or .gif file name, got {path!r}")
    return _write_ffmpeg(track, path, size, fps or 30.0, speed, overlays)


def _write_gif(
    track: ReplayTrack,
    path: str,
    size: tuple[int, int],
    fps: float,
    speed: float,
    overlays: Overlays | None,
) -> int:
    from PIL import Image

    images = []
    for surf in video_frames(track, size, fps, speed, overlays):
        rgb = Image.frombytes("RGB", size, pygame.image.tobytes(surf, "RGB"))
        images.append(
            rgb.quantize(colors=128, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
        )
    images[0].save(
        path,
        save_all=True,
        append_images=images[1:],
        loop=0,
        duration=round(1000 / fps),
        optimize=False,
    )
    return len(images)


def ffmpeg_exe() -> str | None:
    """The ffmpeg that imageio-ffmpeg writes with (its bundled binary), or None without it."""
    try:
        import imageio_ffmpeg

        return str(imageio_ffmpeg.get_ffmpeg_exe())
    except Exception:  # not installed, or its binary is missing
        return None


def _write_ffmpeg(
    track: ReplayTrack,
    path: str,
    size: tuple[int, int],
    fps: float,
    speed: float,
    overlays: Overlays | None,
) -> int:
    """H.264 through imageio-ffmpeg's `write_frames` (RGB frames in, yuv420p out)."""
    if ffmpeg_exe() is None:
        raise RuntimeError(
            "writing .mp4 needs imageio-ffmpeg: pip install -e '.[video]'; or write a .gif"
        )
    import imageio_ffmpeg

    writer = imageio_ffmpeg.write_frames(
        path,
        size,
        fps=fps,
        codec="libx264",
        quality=None,
        macro_block_size=2,  # yuv420p needs even sizes; a multiple of 16 is not required
        ffmpeg_log_level="error",
        output_params=["-crf", "20", "-preset", "veryfast"],
    )
    n = 0
    try:
        writer.send(None)  # start ffmpeg
        for surf in video_frames(track, size, fps, speed, overlays):
            writer.send(pygame.image.tobytes(surf, "RGB"))
            n += 1
        writer.close()
    except (OSError, RuntimeError) as exc:  # ffmpeg stopped: its own message says why
        with contextlib.suppress(Exception):
            writer.close()
        reason = " ".join(str(exc).split())[:300]
        raise RuntimeError(f"ffmpeg failed writing {path}: {reason}") from None
    return n
