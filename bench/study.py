"""How fast a simulated study runs: wall time, trials per second by job count, peak memory,
and the size of a recording per simulated minute.

    python bench/study.py                       # 24 participants x icmpc,vanilla, jobs 1 and 2
    python bench/study.py --participants 6 --jobs 2

Each job count runs the whole study afresh in a temporary folder (`main.py study`'s own code)
and prints its wall time (trials only, and with analysis and report), trials per second, the
peak resident memory of this process and of the largest worker, and the recording size.
Figures on a shared machine are noisy; the ratio between job counts is the useful part.
"""

from __future__ import annotations

import argparse
import resource
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from sandbox.simstudy.study import StudyConfig, run_study  # noqa: E402
from sandbox.simstudy.writeup import write_study  # noqa: E402


def _mib(kib: int) -> float:
    return kib / 1024.0


def recording_size(trials_dir: Path) -> tuple[float, float]:
    """(bytes per simulated minute over all recordings, total MiB)."""
    import json

    total_bytes, total_s = 0, 0.0
    for run in trials_dir.iterdir():
        if not (run / "meta.json").exists():
            continue
        total_bytes += sum(f.stat().st_size for f in run.iterdir())
        meta = json.loads((run / "meta.json").read_text())
        total_s += float((meta.get("outcome") or {}).get("t", 0.0))
    per_min = total_bytes / (total_s / 60.0) if total_s > 0 else float("nan")
    return per_min, total_bytes / 2**20


def main() -> int:
    """Run the study once per job count and print the figures."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--participants", type=int, default=24)
    p.add_argument("--robots", default="icmpc,vanilla")
    p.add_argument("--jobs", default="1,2", help="comma-separated job counts (default: 1,2)")
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()
    robots = tuple(args.robots.split(","))
    cfg = StudyConfig(robots=robots, participants=args.participants, seed=args.seed)
    rates = {}
    for jobs in (int(j) for j in args.jobs.split(",")):
        with tempfile.TemporaryDirectory(prefix="bench_study_") as tmp:
            t0 = time.perf_counter()
            run = run_study(cfg, tmp, jobs=jobs, progress=False)
            write_study(run, tmp)
            total = time.perf_counter() - t0
            per_min, mib = recording_size(Path(tmp) / "trials")
            n = len(run.rows)
            rates[jobs] = n / run.run_wall_s
            me = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
            kids = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
            print(
                f"jobs {jobs}: {n} trials in {run.run_wall_s:.1f} s ({rates[jobs]:.2f} trials/s); "
                f"with analysis and report {total:.1f} s; peak RSS main {_mib(me):.0f} MiB, "
                f"largest worker {_mib(kids):.0f} MiB (at most {_mib(me + jobs * kids):.0f} MiB "
                f"together); recordings {mib:.1f} MiB, {per_min / 1e6:.2f} MB per simulated "
                "minute"
            )
    if len(rates) > 1:
        lo, hi = min(rates), max(rates)
        print(f"speed-up {hi} jobs vs {lo}: {rates[hi] / rates[lo]:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
