"""Frame time of the interactive sandbox: IC-MPC at K samples with every overlay on, 60 FPS loop.

    SDL_VIDEODRIVER=dummy python bench/frames.py            # drawing into memory
    xvfb-run -s "-screen 0 1920x1080x24" python bench/frames.py   # a real X server

Runs the app's own frame (event pump, `runner.step()`, drawing, flip) for `--frames` frames with
a simulated person (committed to a side) so the trial keeps moving, the recording on, and every
overlay showing (belief, planner with rollouts, the model map, tuning). A trial that ends is
restarted at once, as an operator would. Prints the median and p99 of the work per frame (from
the start of the frame to after the flip) and of the paced frame period, against the 16.7 ms a
60 FPS frame has; where the time goes (wall and CPU time of the simulation step, the world, the
side panel and the present, i.e. sending the frame to the display and waiting for it); and, in
the same run, the bare display round trip (updating a 10 x 10 pixel rectangle of a still
window), the floor under any frame on this display and load. Timing figures depend on the
machine's load; the script says when it ran.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
if not (os.environ.get("DISPLAY") or os.environ.get("SDL_VIDEODRIVER")):
    os.environ["SDL_VIDEODRIVER"] = "dummy"

import numpy as np  # noqa: E402

BUDGET_MS = 1000.0 / 60.0
PHASES: dict[str, list[tuple[float, float]]] = {}  # phase -> (wall ms, CPU ms) per call


def timed(name: str, fn):  # type: ignore[no-untyped-def]
    """`fn`, recording the wall and CPU time of each call under PHASES[name]."""

    def wrapper(*args, **kwargs):  # type: ignore[no-untyped-def]
        t0, c0 = time.perf_counter(), time.thread_time()
        try:
            return fn(*args, **kwargs)
        finally:
            wall, cpu = time.perf_counter() - t0, time.thread_time() - c0
            PHASES.setdefault(name, []).append((1e3 * wall, 1e3 * cpu))

    return wrapper


def round_trip(n: int = 300) -> np.ndarray:
    """Wall ms of updating a 10 x 10 px rectangle of the (still) window, n times."""
    import pygame

    out = []
    for _ in range(n):
        pygame.event.pump()
        t0 = time.perf_counter()
        pygame.display.update([pygame.Rect(0, 0, 10, 10)])
        out.append(1e3 * (time.perf_counter() - t0))
    return np.asarray(out)


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print its figures."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--frames", type=int, default=1200, help="frames to time (default: 1200)")
    p.add_argument("--samples", type=int, default=100, help="IC-MPC samples K (default: 100)")
    p.add_argument("--robot", default="icmpc", help="controller (default: icmpc)")
    p.add_argument("--human", default="committed:left", help="simulated person")
    p.add_argument("--size", default="1280x800", help="window size (default: 1280x800)")
    p.add_argument("--no-pace", action="store_true", help="no clock.tick: frames back to back")
    args = p.parse_args(argv)

    import pygame

    import sandbox.ui.app_draw as app_draw
    from agents.spec import TrialSpec
    from sandbox.app import App, AppOptions
    from sandbox.ui.frames import Presenter
    from sandbox.ui.render import Overlays, WorldRenderer

    App._simulate = timed("simulation step", App._simulate)  # type: ignore[method-assign]
    WorldRenderer.draw = timed("world", WorldRenderer.draw)  # type: ignore[method-assign]
    app_draw.draw_panel = timed("side panel", app_draw.draw_panel)
    Presenter.present = timed("present", Presenter.present)  # type: ignore[method-assign]

    w, h = (int(v) for v in args.size.split("x"))
    section = args.robot.split(":")[0]
    with tempfile.TemporaryDirectory() as tmp:
        trial = TrialSpec(
            robot=args.robot,
            human=args.human,
            out=tmp,
            overrides={section: {"samples": str(args.samples)}},
        )
        opts = AppOptions(
            trial,
            size=(w, h),
            pace=False,
            overlays=Overlays(belief=True, planner=True, model=0, tuning=True),
        )
        app = App(opts)
        clock = pygame.time.Clock()
        work, period, plans = [], [], 0
        for _ in range(30):  # warm the caches (fonts, the model map, the static layer)
            app.frame()
        app.frame_ms.clear()
        app.frame_cpu_ms.clear()
        PHASES.clear()
        t_start = time.strftime("%Y-%m-%d %H:%M:%S")
        for _ in range(args.frames):
            app.frame()
            if app.live.runner is not None and app.live.runner.done:
                app.start_trial()
            plans += int(app.live.tick is not None and app.live.tick.decided)
            if not args.no_pace:
                period.append(clock.tick(60))
        work, cpu = app.frame_ms[:], app.frame_cpu_ms[-len(app.frame_ms) :]
        driver = pygame.display.get_driver()
        bare = round_trip()
        app.close()
    wk = np.asarray(work)
    print(f"bench/frames.py  {t_start}  SDL video driver: {driver}  window {w}x{h}")
    print(f"  {args.robot} K={args.samples}, person {args.human}, every overlay on, recording on")
    load = os.getloadavg()[0]
    print(f"  load average {load:.2f} on {os.cpu_count()} cores (others' work adds noise)")
    print(f"  {len(wk)} frames, {plans} with a plan")
    over = np.mean(wk > BUDGET_MS)
    print(
        f"  work per frame: median {np.median(wk):.2f} ms, p99 {np.percentile(wk, 99):.2f} ms, "
        f"max {wk.max():.2f} ms; over {BUDGET_MS:.1f} ms: {over:.1%}"
    )
    cp = np.asarray(cpu)
    print(
        f"  CPU time per frame (this thread; what the loop needs without competition): "
        f"median {np.median(cp):.2f} ms, p99 {np.percentile(cp, 99):.2f} ms"
    )
    if period:
        pd = np.asarray(period[1:], dtype=float)
        print(
            f"  paced frame period: median {np.median(pd):.1f} ms, p99 "
            f"{np.percentile(pd, 99):.1f} ms (target {BUDGET_MS:.1f} ms)"
        )
    print("  where the time goes (per call; the panel is redrawn 10 times a second):")
    for name, calls in PHASES.items():
        a = np.asarray(calls)
        print(
            f"    {name:16s} {len(a):5d} calls  wall median {np.median(a[:, 0]):6.2f} ms, "
            f"p99 {np.percentile(a[:, 0], 99):6.2f} ms;  CPU median {np.median(a[:, 1]):5.2f} ms"
        )
    print(
        f"  bare display round trip (10 x 10 px update): median {np.median(bare):.2f} ms, "
        f"p99 {np.percentile(bare, 99):.2f} ms: the floor under every frame here"
    )
    for name, arr in (("wall", wk), ("CPU", cp)):
        ok = np.percentile(arr, 99) < BUDGET_MS
        print(f"  p99 {name} time per frame {'within' if ok else 'OVER'} the 60 FPS budget")
    return 0


if __name__ == "__main__":
    sys.exit(main())
