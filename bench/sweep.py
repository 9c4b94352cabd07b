"""How fast trials run on the local process pool and on a local Ray, and what a cluster needs.

    python bench/sweep.py                      # the 144-trial study, 2 workers, 3 rounds
    python bench/sweep.py --participants 6 --repeat 1

Each round runs the same study (24 participants x icmpc,vanilla x 3 starts = 144 trials) once
on the local pool and once on a local Ray (both `--jobs` workers, the order alternating) and
prints the trials' wall time and trials per second; the medians over rounds follow, with Ray's
overhead per trial (the difference in worker time per trial) and the overhead of a bare Ray
task that returns a recording's bytes (no trial: Ray's own cost, without the trials' noise).
Starting the Ray session is timed apart (it is paid once per sweep). Then the cluster sizing on
paper: trials per second per core, the bytes each trial sends back to the driver (its recording,
zlib-compressed, and its row), and what a 26 000-trial sweep on 64 cores takes (`--core-rate`
sizes it from another per-core rate, e.g. one measured on an idle machine). The machine is
shared: read the ratios.
"""

from __future__ import annotations

import argparse
import pickle
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from sandbox.simstudy.engine import RayEngine  # noqa: E402
from sandbox.simstudy.study import StudyConfig, run_study  # noqa: E402

SWEEP_TRIALS = 26_000
CLUSTER_CORES = 64


def run_once(cfg: StudyConfig, jobs: int, engine: RayEngine | None) -> dict[str, float]:
    """One study in a temporary folder: trials' wall time, trials, bytes per trial."""
    sent = engine.returned_bytes if engine is not None else 0
    with tempfile.TemporaryDirectory(prefix="bench_sweep_") as tmp:
        run = run_study(cfg, tmp, jobs=jobs, progress=False, engine=engine)
        if engine is not None:
            sent = engine.returned_bytes - sent
        files = [f for d in (Path(tmp) / "trials").iterdir() for f in d.iterdir()]
        rec_bytes = sum(f.stat().st_size for f in files)
        row_bytes = sum(len(pickle.dumps(r)) for r in run.rows)
    n = len(run.rows)
    return {
        "wall": run.run_wall_s,
        "n": n,
        "rec": rec_bytes / n,
        "sent": sent / n,
        "row": row_bytes / n,
    }


def _payload(size: int) -> tuple[dict[str, int], dict[str, bytes]]:
    return {"key": 0}, {"ticks.jsonl": b"x" * size}


def bare_task_ms(engine: RayEngine, size: int, jobs: int, n: int = 200) -> float:
    """Worker time per bare Ray task returning `size` bytes, `jobs` at a time (ms)."""
    ray = engine.ray
    task = ray.remote(num_cpus=1)(_payload)
    ray.get([task.remote(size) for _ in range(jobs * 2)])  # warm workers
    t0 = time.perf_counter()
    pending = [task.remote(size) for _ in range(n)]
    while pending:
        done, pending = ray.wait(pending, num_returns=1)
        ray.get(done)
    return 1e3 * (time.perf_counter() - t0) * jobs / n


def main() -> int:
    """Run the rounds and print the figures."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--participants", type=int, default=24)
    p.add_argument("--robots", default="icmpc,vanilla")
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--core-rate", type=float, help="trials/s per core for the sizing")
    args = p.parse_args()
    cfg = StudyConfig(robots=tuple(args.robots.split(",")), participants=args.participants)
    t0 = time.perf_counter()
    engine = RayEngine(num_cpus=args.jobs, include_dashboard=False).start()
    print(f"Ray session started in {time.perf_counter() - t0:.1f} s (once per sweep)")
    got: dict[str, list[dict[str, float]]] = {"pool": [], "ray": []}
    for r in range(args.repeat):
        for name in ("pool", "ray") if r % 2 == 0 else ("ray", "pool"):
            res = run_once(cfg, args.jobs, engine if name == "ray" else None)
            got[name].append(res)
            print(
                f"round {r + 1} {name:4s}: {res['n']:.0f} trials in {res['wall']:.1f} s, "
                f"{res['n'] / res['wall']:.2f} trials/s",
                flush=True,
            )
    n = got["pool"][0]["n"]
    wall = {k: statistics.median(x["wall"] for x in v) for k, v in got.items()}
    rate = {k: n / w for k, w in wall.items()}
    over_ms = 1e3 * (wall["ray"] - wall["pool"]) * args.jobs / n
    rec = statistics.median(x["rec"] for x in got["ray"])
    sent = statistics.median(x["sent"] for x in got["ray"])
    row = statistics.median(x["row"] for x in got["ray"])
    bare = bare_task_ms(engine, int(sent), args.jobs)
    engine.stop()
    print(
        f"median over {args.repeat} round(s), {args.jobs} workers: pool {rate['pool']:.2f} "
        f"trials/s, Ray {rate['ray']:.2f} trials/s; Ray / pool = {rate['ray'] / rate['pool']:.3f}"
    )
    print(
        f"Ray's overhead per trial: {over_ms:+.1f} ms of worker time (difference of the "
        f"medians); a bare task returning {sent / 1e3:.0f} kB costs {bare:.1f} ms"
    )
    per_core = args.core_rate or rate["pool"] / args.jobs
    back = sent + row
    hours = SWEEP_TRIALS / (per_core * CLUSTER_CORES) / 3600
    mb_s = per_core * CLUSTER_CORES * back / 1e6
    print(
        f"cluster on paper: {per_core:.2f} trials/s per core"
        f"{'' if args.core_rate else ' (this machine, shared)'}; "
        f"{back / 1e3:.0f} kB back per trial (the {rec / 1e3:.0f} kB recording compressed to "
        f"{sent / 1e3:.0f} kB, a {row / 1e3:.1f} kB row); {SWEEP_TRIALS} trials on "
        f"{CLUSTER_CORES} cores: {hours:.2f} h of trials at "
        f"{per_core * CLUSTER_CORES:.0f} trials/s, {SWEEP_TRIALS * back / 1e9:.1f} GB to the "
        f"driver at {mb_s:.0f} MB/s ({8 * mb_s / 1e3:.2f} Gbit/s)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
