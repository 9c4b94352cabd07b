"""What compiling the per-tick path with mypyc gives: the same trials bit for bit, in less time.

    python bench/compiled.py                 # build a compiled copy in a temporary folder, check it
    python bench/compiled.py --runs 7 --human population:3
    python bench/compiled.py --keep /tmp/compiled    # leave the copy (run bench/*.py inside it)

The per-tick path is typed Python (the simulated people, the world's bookkeeping, the driver,
the runner, the safety layer and the geofence), and what costs time in it is the interpreter:
function calls and float arithmetic on boxed floats. mypyc (part of mypy, in the `dev` extra)
compiles such modules to C extensions with the same semantics and the same IEEE arithmetic
and libm calls. This script copies this checkout's packages into a folder, compiles `MODULES`
there with the system's C compiler, checks with `bench/fingerprint.py --diff` that the copy
runs the 48 trials of this checkout bit for bit, and prints `bench/physics.py` for this checkout
and for the copy. Nothing in this checkout is compiled or changed.

The copy is for measuring: a compiled class cannot be subclassed or patched from interpreted
code (`sandbox.reproduce` subclasses the driver; some tests patch methods or attributes), and a
compiled module next to its source would shadow every later edit of it, so the project itself
runs interpreted.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("agents", "sandbox", "scenes", "bench")
# the modules of one tick, without the recorder (its line formatting is C already)
MODULES = (
    "agents/geometry.py",
    "agents/diffdrive.py",
    "agents/geofence.py",
    "agents/safety.py",
    "agents/runner.py",
    "agents/humans/walking.py",
    "agents/humans/passing.py",
    "agents/humans/carrying.py",
    "agents/humans/foresight.py",
    "agents/humans/gait.py",
    "agents/humans/leading.py",
    "agents/humans/committed.py",
    "agents/humans/responsive.py",
    "agents/humans/side_walker.py",
    "agents/humans/population.py",
    "sandbox/world_outcomes.py",
    "sandbox/world.py",
    "sandbox/sim_driver.py",
)


def _run(args: list[str], cwd: Path) -> str:
    """Run `python ARGS` in `cwd`; its output, or exit 1 with the output's tail on a failure."""
    done = subprocess.run(
        [sys.executable, *args], cwd=cwd, capture_output=True, text=True, check=False
    )
    if done.returncode != 0:
        tail = (done.stdout + done.stderr).strip().splitlines()[-15:]
        print(f"bench/compiled.py: `python {' '.join(args)}` failed in {cwd}:", *tail, sep="\n")
        raise SystemExit(1)
    return done.stdout


def build(folder: Path) -> None:
    """Copy the packages into `folder` and compile `MODULES` there (a few minutes)."""
    ignore = shutil.ignore_patterns("__pycache__", "*.so", "*.pyc")
    for name in PACKAGES:
        shutil.copytree(ROOT / name, folder / name, ignore=ignore)
    shutil.copy2(ROOT / "pyproject.toml", folder / "pyproject.toml")  # mypy's settings
    _run(["-m", "mypyc", *MODULES], folder)


def main(argv: list[str] | None = None) -> int:
    """Build, check and time the compiled copy; returns the exit code."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--runs", type=int, default=5, help="bench/physics.py runs (default 5)")
    p.add_argument("--human", default="committed:left", help="the person of bench/physics.py")
    p.add_argument("--keep", type=Path, help="build into this new folder and leave it")
    args = p.parse_args(argv)
    try:
        import mypyc  # noqa: F401
    except ImportError:
        print("bench/compiled.py: needs mypyc (part of mypy: pip install -e '.[dev]')")
        return 2
    if shutil.which("cc") is None and shutil.which("gcc") is None:
        print("bench/compiled.py: needs a C compiler (cc or gcc) on the PATH")
        return 2
    if args.keep is not None and args.keep.exists():
        print(f"bench/compiled.py: --keep: expected a new folder, {args.keep} exists")
        return 2
    with tempfile.TemporaryDirectory() as tmp:
        folder = args.keep or Path(tmp) / "compiled"
        folder.mkdir(parents=True)
        print(f"compiling {len(MODULES)} modules in {folder} ...", flush=True)
        build(folder)
        reference = Path(tmp) / "reference.txt"
        _run(["bench/fingerprint.py", "--out", str(reference)], ROOT)
        same = _run(["bench/fingerprint.py", "--diff", str(reference)], folder)
        print("fingerprint of the compiled copy:", same.strip().splitlines()[-1])
        bench = ["bench/physics.py", "--runs", str(args.runs), "--human", args.human]
        for label, where in (("this checkout", ROOT), ("compiled copy", folder)):
            print(f"{label}:", _run(bench, where).rstrip(), sep="\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
