"""How many times faster than real time a headless trial runs (the stop robot, a committed person).

    python bench/physics.py                  # 5 runs of a 60 s trial, with and without recorder
    python bench/physics.py --runs 9 --start behind --human committed:right
    python bench/physics.py --profile        # cProfile of one trial without the recorder

Each run builds the trial through `sandbox.trial.build_trial` (the path every front end takes)
and times `EpisodeRunner.run()` (reset included) with `time.perf_counter`. The stop robot holds
the stick, so the trial lasts the whole `--max-time`. It prints the median and the spread of the
real-time factor (simulated seconds per wall second) and of the time per tick, without and with
the run-directory recorder (written to a temporary folder). Figures on a loaded machine are noisy;
the two variants are interleaved run by run so that their ratio stays fair.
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

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from agents.spec import TrialSpec  # noqa: E402
from sandbox.trial import build_trial  # noqa: E402


def one_run(spec: TrialSpec) -> tuple[float, int, str]:
    """Run one trial; return (wall seconds, ticks, outcome kind)."""
    runner = build_trial(spec)
    t0 = time.perf_counter()
    result = runner.run()
    return time.perf_counter() - t0, result.ticks, result.outcome.kind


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
    args = p.parse_args(argv)
    base = TrialSpec(
        scene=args.scene, start=args.start, robot=args.robot, human=args.human, out=None
    ).but(max_time=args.max_time)
    if args.profile:
        prof = cProfile.Profile()
        prof.enable()
        one_run(base)
        prof.disable()
        pstats.Stats(prof).sort_stats("tottime").print_stats(25)
        return 0
    results: dict[str, list[tuple[float, int]]] = {"no recorder": [], "recorder": []}
    with tempfile.TemporaryDirectory() as tmp:
        one_run(base.but(max_time=1.0))
        for i in range(args.runs):
            for label, out in (("no recorder", None), ("recorder", tmp)):
                spec = base.but(out=out, name=f"bench{i}")
                wall, ticks, kind = one_run(spec)
                results[label].append((wall, ticks))
    print(
        f"{args.robot} robot, {args.human}, {args.scene}/{args.start}, "
        f"{args.max_time:g} s trials ({kind}), {args.runs} runs each"
    )
    medians = {}
    for label, rows in results.items():
        factors = sorted(ticks / build_tick_hz() / wall for wall, ticks in rows)
        per_tick = sorted(1e6 * wall / ticks for wall, ticks in rows)
        medians[label] = statistics.median(factors)
        print(
            f"  {label:12s} {medians[label]:7.0f}x real time "
            f"(min {factors[0]:.0f}x, max {factors[-1]:.0f}x); "
            f"{statistics.median(per_tick):6.1f} us per tick"
        )
    print(f"  recorder costs {100 * (1 - medians['recorder'] / medians['no recorder']):.0f} %")
    return 0


def build_tick_hz() -> float:
    """The default world's tick rate, Hz."""
    from sandbox.world import WorldConfig

    return WorldConfig().tick_hz


if __name__ == "__main__":
    raise SystemExit(main())
