"""Export and import time of a 60 s trial as a ROS 2 bag, and bag size per simulated minute.

    python bench/bags.py                 # 5 runs of each, IC-MPC, a committed person
    python bench/bags.py --runs 9 --debug

The trial is IC-MPC with `icmpc.v_max=0.1` so that it lasts the whole 60 s (it plans at 15 Hz
every tick of the way; the simulator ticks at 60 Hz). Each run exports the run directory to an
MCAP and a sqlite3 bag (`sandbox.bags.export.export_runs`) and imports both back
(`sandbox.bags.importer.import_bag`), interleaved run by run so ratios stay fair on a loaded
machine; it prints the medians, the time per tick, and the size on disk per simulated minute of
the bag (storage file + metadata.yaml) against the run directory (ticks.jsonl + meta.json).
`--debug` records the trial with --debug (30 rollouts per plan in the JSONL; the bag keeps 5 as
paths and all of them in the decision info).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from agents.spec import TrialSpec  # noqa: E402
from sandbox.bags.export import export_runs  # noqa: E402
from sandbox.bags.importer import import_bag  # noqa: E402
from sandbox.trial import build_trial  # noqa: E402


def size(folder: Path) -> int:
    """Bytes of the files in `folder`."""
    return sum(p.stat().st_size for p in folder.iterdir() if p.is_file())


def main(argv: list[str] | None = None) -> int:
    """Print the figures; returns the exit code."""
    p = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    p.add_argument("--runs", type=int, default=5)
    p.add_argument("--debug", action="store_true", help="record the trial with --debug")
    args = p.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmpdir:
        tmp = Path(tmpdir)
        spec = TrialSpec(
            robot="icmpc",
            human="committed:left",
            max_time=60.0,
            out=str(tmp / "r"),
            overrides={"icmpc": {"v_max": 0.1}},
            debug=args.debug,
            name="trial",
        )
        result = build_trial(spec).run()
        run = Path(result.recording or "")
        minutes = result.sim_time_s / 60.0
        print(
            f"trial: {result.outcome.kind} at {result.sim_time_s:.1f} s, {result.ticks} ticks"
            f"{' (--debug)' if args.debug else ''}"
        )
        times: dict[str, list[float]] = {}
        sizes: dict[str, int] = {"jsonl": size(run)}
        for k in range(args.runs):
            for storage in ("mcap", "sqlite3"):
                t0 = time.perf_counter()
                (bag,) = export_runs(run, tmp / f"b{k}" / storage, storage)
                t1 = time.perf_counter()
                import_bag(bag, tmp / f"i{k}" / storage)
                t2 = time.perf_counter()
                times.setdefault(f"export {storage}", []).append(t1 - t0)
                times.setdefault(f"import {storage}", []).append(t2 - t1)
                sizes[storage] = size(bag)
        print(f"\nmedians of {args.runs} runs (s; ms per tick):")
        for name, ts in times.items():
            med = statistics.median(ts)
            print(
                f"  {name:15s} {med:6.2f} s  {1e3 * med / result.ticks:6.3f} ms/tick  "
                f"(min {min(ts):.2f}, max {max(ts):.2f})"
            )
        print("\nsize per simulated minute:")
        for name, n in sizes.items():
            ratio = n / sizes["jsonl"]
            print(f"  {name:8s} {n / minutes / 1e6:6.2f} MB/min  ({ratio:.2f}x the run directory)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
