"""`python main.py` with no command: the interactive sandbox when a display is available,
otherwise a headless demonstration on the lab scene."""

from __future__ import annotations

import argparse
import importlib.util
import os

DISPLAY_VARIABLES = ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER")
DEMO = (("side", "left"), ("behind", "left"), ("front", "right"))  # (start, the person's side)
ROBOTS = ("icmpc", "vanilla")  # the comparison the demo shows, when both are registered


def has_display() -> bool:
    """True when a window can open: DISPLAY, WAYLAND_DISPLAY or an explicit SDL_VIDEODRIVER."""
    return any(os.environ.get(k) for k in DISPLAY_VARIABLES)


def run(args: argparse.Namespace) -> int:
    """Open the app, or run the headless demo."""
    if has_display() and importlib.util.find_spec("sandbox.app") is not None:
        os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
        from sandbox import app

        return app.run_default()
    return headless_demo()


def headless_demo(out: str = "recordings") -> int:
    """The lab's three starts with a simulated person who keeps to one side of the box, with
    IC-MPC and with Vanilla-MPC: prints each outcome, the side the team passed and how soon the
    robot's belief settled, and where the recordings are."""
    from agents.recording import load_recording
    from agents.registry import AGENTS
    from agents.spec import TrialSpec
    from sandbox.analysis.metrics import trial_metrics
    from sandbox.cli.common import recordings_folder, run_interruptible
    from sandbox.trial import build_trial

    robots = [r for r in ROBOTS if r in AGENTS] or ["straight"]
    recordings_folder(out)
    print(f"No display ({', '.join(DISPLAY_VARIABLES)} unset): running the headless demo.")
    print(
        "Lab scene: a simulated person who keeps to one side of the box carries the stick with "
        f"the robot running {' and then '.join(robots)}.\n"
        "  'settled' is when the robot's belief about the passing side stays below 0.1 bit."
    )
    paths = []
    for seed, (start, side) in enumerate(DEMO):
        for robot in robots:
            spec = TrialSpec("lab", start, robot, f"committed:{side}", seed, out=out)
            result = run_interruptible(build_trial(spec))
            if result is None:
                return 130
            m = trial_metrics(load_recording(result.recording)) if result.recording else {}
            settled = m.get("t_low_entropy_s")
            o = result.outcome
            print(
                f"  {start:6s} person keeps {side:5s} {robot:8s} {o.kind:13s} at {o.t:4.1f} s, "
                f"passed {m.get('side') or '-':5s} settled "
                f"{'never' if settled is None else f'at {settled:4.1f} s'}  ({o.cause})"
            )
            paths.append(result.recording)
    print(f"{len(paths)} recordings (meta.json + ticks.jsonl each) under {out}/, e.g.")
    print(f"  {paths[0]}")
    print("More: python main.py --help; python main.py rollout --help; python main.py scenes")
    print("      python main.py replay RUN_DIR [--video out.gif] to watch one")
    return 0
