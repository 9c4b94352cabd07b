"""`main.py replay RUN_DIR`: play a recording back (pause, step, scrub, speed, overlays), or write
it to a video with `--video out.mp4` / `out.gif` without opening a window."""

from __future__ import annotations

import argparse
import os

from sandbox.cli.common import positive_float, positive_int
from sandbox.cli.play import parse_size

HELP = "play a recording back in a window, or write it to a video (--video out.mp4|.gif)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the replay arguments."""
    p.add_argument("run_dir", metavar="RUN_DIR", help="a run directory (meta.json + ticks.jsonl)")
    p.add_argument("--video", metavar="FILE", help="write a .mp4 or .gif instead of a window")
    p.add_argument("--speed", type=positive_float, default=1.0, help="playback speed (default: 1)")
    p.add_argument(
        "--fps",
        type=positive_float,
        default=None,
        help="video frames per second (default: 30 for mp4, 12 for gif)",
    )
    p.add_argument("--size", default=None, help="frame size WxH (1280x800; gif 960x600)")
    p.add_argument(
        "--overlays",
        default="belief,planner",
        help="belief, planner, model or none (default: belief,planner)",
    )
    p.add_argument("--frames", type=positive_int, help="window: run this many frames, then exit")


def _overlays(text: str):  # type: ignore[no-untyped-def]
    from sandbox.cli.common import UsageError
    from sandbox.ui.render import Overlays

    names = {s.strip() for s in text.split(",") if s.strip()}
    unknown = names - {"belief", "planner", "model", "none"}
    if unknown:
        raise UsageError(
            f"--overlays: unknown {', '.join(sorted(unknown))}; "
            "expected belief, planner, model or none"
        )
    return Overlays("belief" in names, "planner" in names, 0 if "model" in names else None, False)


def run(args: argparse.Namespace) -> int:
    """Replay in a window, or write the video."""
    from agents.recording import load_recording
    from sandbox.cli.common import UsageError
    from sandbox.cli.default import has_display

    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
    if not os.path.isdir(args.run_dir):
        raise UsageError(f"{args.run_dir}: expected a run directory (meta.json + ticks.jsonl)")
    from sandbox.replay import ReplayTrack

    track = ReplayTrack(load_recording(args.run_dir))
    overlays = _overlays(args.overlays)
    if args.video:
        from sandbox.ui.replay_view import write_video

        gif = args.video.lower().endswith(".gif")
        size = parse_size(args.size or ("960x600" if gif else "1280x800"))
        try:
            n = write_video(track, args.video, size, args.fps, args.speed, overlays)
        except (RuntimeError, ValueError) as exc:
            raise UsageError(str(exc)) from None
        print(f"wrote {args.video}: {n} frames of {track.rec.path.name}")
        return 0
    if not has_display():
        if args.frames is None:
            raise UsageError("no display: use --video out.mp4 (or .gif), or set DISPLAY")
        os.environ["SDL_VIDEODRIVER"] = "dummy"
    from sandbox.ui.replay_view import ReplayApp

    size = parse_size(args.size or "1280x800")
    return ReplayApp(track, size, overlays=overlays).run(args.frames)
