"""How many times faster than real time a headless trial runs (the stop robot, a committed person).

    python bench/physics.py                  # 5 runs of a 60 s trial, with and without recorder
    python bench/physics.py --runs 9 --start behind --human committed:right
    python bench/physics.py --profile        # cProfile of one trial without the recorder
    python bench/physics.py --profile --recorded     # ... with it

Each run builds the trial through `sandbox.trial.build_trial` (the path every front end takes)
and times `EpisodeRunner.run()` (reset included) with `time.perf_counter` (wall) and
`time.process_time` (CPU). The stop robot holds the stick, so the trial lasts the whole
`--max-time`. It prints the median and the spread of the real-time factor (simulated seconds per
wall second) and the median wall and CPU time per tick of three variants: without the recorder,
with the run-directory recorder (written to a temporary folder), and without the recorder with
the person's commands played back from a tape of the first run (the same trajectory without the
person model: the difference is what the person model costs a tick). On a loaded machine the
CPU figures are the steadier ones; the variants are interleaved run by run so that their ratios
stay fair.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from agents.spec import TrialSpec  # noqa: E402
from agents.types import HumanCommand, Observation  # noqa: E402
from sandbox.trial import build_trial  # noqa: E402

VARIANTS = ("no recorder", "recorder", "taped person")


class _Tape:
    """A recorder that keeps the person's command of every tick."""

    def __init__(self) -> None:
        self.commands: list[HumanCommand] = []

    def open(self, meta: dict[str, Any]) -> None:
        self.commands = []

    def write(self, tick: Any) -> None:
        self.commands.append(tick.human_cmd)

    def close(self, outcome: Any) -> None:
        pass


class _TapedPerson:
    """A person who gives the taped commands in order, whatever the observation."""

    name = "taped"

    def __init__(self, commands: list[HumanCommand]) -> None:
        self._next = iter(commands).__next__

    def reset(self, scene: Any, start: str, rng: Any) -> None:
        pass

    def read(self, obs: Observation) -> HumanCommand:
        return self._next()


def one_run(spec: TrialSpec, human: Any = None) -> tuple[float, float, int, str]:
    """Run one trial; return (wall seconds, CPU seconds, ticks, outcome kind)."""
    runner = build_trial(spec, human=human)
    t0, c0 = time.perf_counter(), time.process_time()
    result = runner.run()
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return wall, cpu, result.ticks, result.outcome.kind


def tape(spec: TrialSpec) -> list[HumanCommand]:
    """The person's commands, tick by tick, of one run of `spec` (not recorded)."""
    runner = build_trial(spec)
    taped = _Tape()
    runner.recorder = taped
    runner.run()
    return taped.commands


def main(argv: list[str] | None = None) -> int:
    """Print the real-time factors; returns the exit code."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--runs", type=int, default=5, help="runs per variant (default 5)")
    p.add_argument("--max-time", type=float, default=60.0, help="trial length, s (default 60)")
    p.add_argument("--scene", default="lab")
    p.add_argument("--start", default="side")
    p.add_argument("--robot", default="stop")
    p.add_argument("--human", default="committed:left")
    p.add_argument("--profile", action="store_true", help="profile one run and print the top")
    p.add_argument("--recorded", action="store_true", help="with --profile: record the run")
    args = p.parse_args(argv)
    base = TrialSpec(
        scene=args.scene, start=args.start, robot=args.robot, human=args.human, out=None
    ).but(max_time=args.max_time)
    if args.profile:
        with tempfile.TemporaryDirectory() as tmp:
            spec = base.but(out=tmp if args.recorded else None, name="profiled")
            one_run(spec.but(max_time=1.0, name="warm-up"))  # imports and first uses
            prof = cProfile.Profile()
            prof.enable()
            one_run(spec)
            prof.disable()
        pstats.Stats(prof).sort_stats("tottime").print_stats(25)
        return 0
    results: dict[str, list[tuple[float, float, int]]] = {label: [] for label in VARIANTS}
    commands = tape(base)
    with tempfile.TemporaryDirectory() as tmp:
        one_run(base.but(max_time=1.0))
        for i in range(args.runs):
            for label in VARIANTS:
                spec = base.but(out=tmp if label == "recorder" else None, name=f"bench{i}")
                taped = _TapedPerson(commands) if label == "taped person" else None
                wall, cpu, ticks, kind = one_run(spec, taped)
                results[label].append((wall, cpu, ticks))
    print(
        f"{args.robot} robot, {args.human}, {args.scene}/{args.start}, "
        f"{args.max_time:g} s trials ({kind}), {args.runs} runs each"
    )
    factors, cpu_us = {}, {}
    for label, rows in results.items():
        f = sorted(ticks / build_tick_hz() / wall for wall, _, ticks in rows)
        wall_us = statistics.median(1e6 * wall / ticks for wall, _, ticks in rows)
        factors[label] = statistics.median(f)
        cpu_us[label] = statistics.median(1e6 * cpu / ticks for _, cpu, ticks in rows)
        print(
            f"  {label:12s} {factors[label]:7.0f}x real time "
            f"(min {f[0]:.0f}x, max {f[-1]:.0f}x); "
            f"{wall_us:6.1f} us wall, {cpu_us[label]:6.1f} us CPU per tick"
        )
    print(f"  recorder costs {cpu_us['recorder'] - cpu_us['no recorder']:.1f} us CPU per tick")
    person = cpu_us["no recorder"] - cpu_us["taped person"]
    print(f"  the person model ({args.human}) costs {person:.1f} us CPU per tick")
    return 0


def build_tick_hz() -> float:
    """The default world's tick rate, Hz."""
    from sandbox.world import WorldConfig

    return WorldConfig().tick_hz


if __name__ == "__main__":
    raise SystemExit(main())
