"""The live window's frame bookkeeping: what reaches the display and what each frame cost.

`Presenter` sends the whole window to the display when something besides the team changed
(the layout, the panel, an overlay, the camera, the help, a finished trial) and otherwise
only the workspace with a margin and the notices, plus the side panel every `PANEL_EVERY`
frames; on
X11 this halves what the X server copies per frame. `FrameTimes` keeps the wall and CPU time of
each frame's work and the paced frame period (ms) for the HUD and `play --stats`
(`frame_stats`). `save_png` writes the window to a file. Nothing here advances the trial: the
app's frame calls `runner.step()`, and timing is this module's only use of the clock.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pygame

from sandbox.ui.camera import Camera
from scenes.model import Workspace

PANEL_EVERY = 6  # frames between panel redraws when nothing else changed (10 Hz at 60 FPS)
MARGIN_M = 0.6  # m around the workspace where plans and the person may be drawn


class Presenter:
    """Decides, frame by frame, whether the whole window or only its moving parts go out."""

    def __init__(self) -> None:
        self.full_until = 0  # frames numbered below this are sent whole
        self._last_cam: Camera | None = None
        self._extra: list[pygame.Rect] = []  # the extra rectangles of the last frame

    def invalidate(self, frame_no: int) -> None:
        """Send the whole window in frame `frame_no` and the next (the layout, panel or overlays
        changed; the second frame covers a change made after this frame's draw)."""
        self.full_until = frame_no + 2

    def needs_full(self, frame_no: int, cam: Camera | None, busy: bool) -> bool:
        """True when frame `frame_no` must go out whole: invalidated, `busy` (help, notices or a
        finished trial on screen) or the camera moved since the previous frame."""
        full = self.full_until > frame_no or busy or cam != self._last_cam
        self._last_cam = cam
        return full

    @staticmethod
    def panel_due(frame_no: int) -> bool:
        """True on the frames that redraw and send the side panel regardless (10 Hz at 60 FPS)."""
        return frame_no % PANEL_EVERY == 0

    def present(
        self,
        full: bool,
        frame_no: int,
        cam: Camera | None,
        workspace: Workspace,
        world_rect: pygame.Rect,
        panel_rect: pygame.Rect,
        extra: list[pygame.Rect] | None = None,
    ) -> None:
        """Flip the whole window when `full`, else update the workspace (plus `MARGIN_M`,
        clipped to `world_rect`), the `extra` rectangles (the notices) and those of the
        previous frame (where a notice may have gone) and, when `panel_due`, `panel_rect`."""
        extra = list(extra or [])
        before, self._extra = self._extra, extra
        if full:
            pygame.display.flip()
            return
        assert cam is not None
        ws, m = workspace, MARGIN_M
        x0, y0 = cam.px(ws.x_min - m, ws.y_max + m)
        x1, y1 = cam.px(ws.x_max + m, ws.y_min - m)
        rects = [pygame.Rect(int(x0), int(y0), int(x1 - x0) + 1, int(y1 - y0) + 1).clip(world_rect)]
        rects += [r.clip(world_rect) for r in extra + before]
        if self.panel_due(frame_no):
            rects.append(panel_rect)
        pygame.display.update(rects)


class FrameTimes:
    """Wall and CPU time of each frame's work and the paced frame period, ms."""

    def __init__(self) -> None:
        self.work_ms: list[float] = []  # wall time from the start of a frame to after its flip
        self.cpu_ms: list[float] = []  # CPU time of this thread in it (load-independent)
        self.period_ms: list[float] = []  # what `clock.tick(fps)` returned after each frame
        self._t0, self._c0 = 0.0, 0.0

    def begin(self) -> None:
        """A frame's work starts."""
        self._t0, self._c0 = time.perf_counter(), time.thread_time()

    def end(self) -> None:
        """The frame's work (since `begin`) is done: record its wall and CPU time."""
        self.work_ms.append(1e3 * (time.perf_counter() - self._t0))
        self.cpu_ms.append(1e3 * (time.thread_time() - self._c0))

    def recent_median(self, n: int = 60) -> float | None:
        """Median work of the last `n` frames, ms (None before the first frame)."""
        return float(np.median(self.work_ms[-n:])) if self.work_ms else None

    def summary(self) -> str:
        """The `--stats` line: `frame_stats` of the work and the period."""
        return frame_stats(self.work_ms, self.period_ms)


class FramePacer:
    """The one pacing of every window (the sandbox, the pilot, the replay viewer): frames at
    `fps` on `pygame.time.Clock`, the windows' only use of the wall clock. `pace=False` runs
    frames back to back (benchmarks of the work per frame)."""

    def __init__(self, fps: float, *, pace: bool = True) -> None:
        self.fps, self.pace = fps, pace
        self.clock = pygame.time.Clock()
        self.period_ms: list[float] = []  # what `clock.tick(fps)` returned after each frame

    def run(self, frame: Callable[[], bool], frames: int | None = None) -> int:
        """Call `frame()` until it returns False or `frames` frames ran, pacing after each;
        returns the number of frames that ran."""
        n = 0
        while frames is None or n < frames:
            if not frame():
                break
            n += 1
            if self.pace:
                self.period_ms.append(float(self.clock.tick(self.fps)))
        return n


def frame_stats(work_ms: list[float], period_ms: list[float]) -> str:
    """Median and p99 of the work per frame (and of the paced period), ms."""
    if not work_ms:
        return "no frames"
    w = np.asarray(work_ms[1:] or work_ms)  # the first frame pays for caches
    text = (
        f"frames {len(work_ms)}: work per frame median {np.median(w):.2f} ms, "
        f"p99 {np.percentile(w, 99):.2f} ms, max {w.max():.2f} ms"
    )
    if period_ms:
        p = np.asarray(period_ms[1:] or period_ms)
        text += f"; frame period median {np.median(p):.1f} ms, p99 {np.percentile(p, 99):.1f} ms"
    return text


def save_png(surface: pygame.Surface, path: str | None = None, folder: str | None = None) -> str:
    """Save `surface` as PNG at `path`, or when it is None as screenshot_<date-time>.png in
    `folder` (default: the working directory); makes the missing folders; the path written."""
    if path is None:
        path = str(Path(folder or ".") / f"screenshot_{time.strftime('%Y%m%d-%H%M%S')}.png")
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    pygame.image.save(surface, path)
    return path
