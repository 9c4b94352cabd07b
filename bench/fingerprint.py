"""Fingerprint a fixed set of mixed trials: one hash of the world truth and the commands of each.

A refactor that means to change no behaviour must leave every line of this script's output as it
was. The set mixes 8 kinds of person, 2 robots and the 3 lab starts (48 trials); each trial's
hash covers, tick by tick, the observation, the robot's command after the safety layer, the
person's command, the ground truth of the world, the events (wall-clock ones excepted) and the
outcome.

    python bench/fingerprint.py                 # the 48 trials, 2 worker processes
    python bench/fingerprint.py --out before.txt     # then change the code, and:
    python bench/fingerprint.py --diff before.txt    # exit 1 if any trial differs
    python bench/fingerprint.py --recorded --out rec.txt  # the recording's bytes instead

`--recorded` checks the recorder too: 12 mixed trials (IC-MPC, Vanilla-MPC and the stop robot;
several people, starts and scenes; motion-capture noise; a debug recording; goals, collisions
and timeouts) are written by the run-directory recorder, and each line hashes the bytes of
`ticks.jsonl` with the wall-clock parts taken out (the `plan_ms` of the decision info and the
`plan_overrun` events), so a change to how a recording is written must leave it byte for byte.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import re
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

PEOPLE = (
    "committed:left",
    "committed:right",
    "responsive",
    "switcher",
    "hesitant:committed:right",
    "population:3",
    "population:10",
    "population:17",
)
ROBOTS = ("icmpc", "vanilla")
STARTS = ("side", "behind", "front")
# wall-clock facts: recorded, but they never decide a simulated trial's course
WALL_CLOCK_EVENTS = ("plan_overrun",)
# the recorded trials: robot, person, scene, start, seed, debug recording, --set overrides
NOISE = {"world": {"mocap_noise_xy": 0.01, "mocap_noise_theta": 0.02, "odom_noise_v": 0.01}}
RECORDED: tuple[tuple[str, str, str, str, int, bool, dict[str, dict[str, Any]]], ...] = (
    ("icmpc", "population:3", "lab", "side", 31, False, {}),
    ("icmpc", "committed:right", "lab", "side", 11, False, {}),
    ("icmpc", "responsive", "lab", "behind", 23, False, {}),
    ("icmpc", "committed:left", "lab", "front", 2, False, NOISE),
    ("icmpc", "population:10", "lab", "side", 5, True, {}),
    ("icmpc", "switcher", "corridor", "side", 7, False, {}),
    ("vanilla", "switcher", "lab", "side", 33, False, {}),
    ("vanilla", "population:10", "lab", "behind", 68, False, {}),
    ("vanilla", "hesitant:committed:right", "lab", "front", 46, False, {}),
    ("vanilla:paper", "committed:left", "two_obstacles", "behind", 3, False, {}),
    ("stop", "committed:left", "lab", "side", 0, False, {}),
    ("stop", "population:17", "lab", "behind", 4, False, NOISE),
)
_PLAN_MS = re.compile(r',?"plan_ms":[^,}\]]*')
_OVERRUN = re.compile(r'\[[^\[\]"]*,"plan_overrun","[^"]*"\],?')


def _plain(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value


class _Hasher:
    """A recorder that hashes each tick instead of writing it."""

    def __init__(self) -> None:
        self.h = hashlib.sha256()

    def open(self, meta: dict[str, Any]) -> None:
        self.h = hashlib.sha256()

    def write(self, tick: Any) -> None:
        events = [asdict(e) for e in tick.events if e.kind not in WALL_CLOCK_EVENTS]
        row = {
            "i": tick.i,
            "obs": asdict(tick.obs),
            "robot_cmd": asdict(tick.robot_cmd),
            "human_cmd": asdict(tick.human_cmd),
            "decided": tick.decided,
            "truth": _plain(dict(tick.truth)),
            "events": events,
            "outcome": asdict(tick.outcome) if tick.outcome else None,
        }
        self.h.update(json.dumps(row, sort_keys=True, default=repr).encode())

    def close(self, outcome: Any) -> None:
        pass


def fingerprint(robot: str, human: str, start: str, seed: int, max_time: float) -> str:
    """`ROBOT HUMAN START SEED OUTCOME TICKS HASH` of one trial, recorded nowhere."""
    from agents.spec import TrialSpec
    from sandbox.trial import build_trial

    spec = TrialSpec(robot=robot, human=human, start=start, seed=seed, max_time=max_time, out=None)
    runner = build_trial(spec)
    hasher = _Hasher()
    runner.recorder = hasher
    result = runner.run()
    digest = hasher.h.hexdigest()[:16]
    return f"{robot} {human} {start} {seed} {result.outcome.kind} {result.ticks} {digest}"


def recorded(
    robot: str,
    human: str,
    scene: str,
    start: str,
    seed: int,
    debug: bool,
    overrides: dict[str, dict[str, Any]],
    max_time: float,
) -> str:
    """`ROBOT HUMAN SCENE/START SEED OUTCOME TICKS HASH` of one recorded trial: the hash of its
    `ticks.jsonl` without the wall-clock parts."""
    from agents.spec import TrialSpec
    from sandbox.trial import build_trial

    with tempfile.TemporaryDirectory() as tmp:
        spec = TrialSpec(
            scene=scene,
            start=start,
            robot=robot,
            human=human,
            seed=seed,
            max_time=max_time,
            overrides=overrides,
            out=tmp,
            name="trial",
            debug=debug,
        )
        result = build_trial(spec).run()
        h = hashlib.sha256()
        with open(Path(tmp) / "trial" / "ticks.jsonl", encoding="utf-8") as fh:
            for line in fh:
                line = _OVERRUN.sub("", _PLAN_MS.sub("", line))
                h.update(line.replace(',"ev":[]', "").replace(",]", "]").encode())
    tag = f"{robot} {human} {scene}/{start}{' debug' if debug else ''}"
    tag += " noise" if overrides else ""
    return f"{tag} {seed} {result.outcome.kind} {result.ticks} {h.hexdigest()[:16]}"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--max-time", type=float, default=40.0, help="s per trial (default: 40)")
    p.add_argument("--out", help="also write the lines to this file")
    p.add_argument("--diff", help="compare with a file written by --out; exit 1 on a difference")
    p.add_argument(
        "--recorded", action="store_true", help="hash the recordings of 12 trials instead"
    )
    args = p.parse_args()
    if args.recorded:
        job: Any = recorded
        cases: list[tuple[Any, ...]] = [(*case, args.max_time) for case in RECORDED]
    else:
        job = fingerprint
        cases = [
            (robot, human, start, 11 * k + j, args.max_time)
            for k, human in enumerate(PEOPLE)
            for robot in ROBOTS
            for j, start in enumerate(STARTS)
        ]
    with ProcessPoolExecutor(args.jobs) as pool:
        lines = list(pool.map(job, *zip(*cases, strict=True)))
    total = hashlib.sha256("\n".join(lines).encode()).hexdigest()[:16]
    for line in lines:
        print(line)
    print(f"all {len(lines)} trials: {total}")
    if args.out:
        Path(args.out).write_text("\n".join([*lines, f"all: {total}"]) + "\n")
    if args.diff:
        before = Path(args.diff).read_text().splitlines()
        after = [*lines, f"all: {total}"]
        changed = [(b, a) for b, a in zip(before, after, strict=False) if b != a]
        for b, a in changed:
            print(f"- {b}\n+ {a}")
        if changed or len(before) != len(after):
            print(f"{len(changed)} line(s) differ", file=sys.stderr)
            raise SystemExit(1)
        print("identical")


if __name__ == "__main__":
    main()
