"""The robot installs numpy (and its hardware libraries) only: the robot command must run
with the laptop-side libraries missing."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BLOCKED = ("pymunk", "pygame", "scipy", "matplotlib")

SCRIPT = f"""
import sys
for name in {BLOCKED!r}:
    sys.modules[name] = None  # any import of it now raises ImportError
from sandbox.cli import main
code = main(sys.argv[1:])
loaded = [m for m in {BLOCKED!r} if sys.modules.get(m) is not None]
assert not loaded, loaded
sys.exit(code)
"""


def test_the_robot_loop_runs_without_the_laptop_side_libraries(tmp_path):
    args = ["robot", "--driver", "fake", "--max-time", "2", "--out", str(tmp_path)]
    done = subprocess.run(
        [sys.executable, "-c", SCRIPT, *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    runs = [p for p in tmp_path.iterdir() if (p / "meta.json").is_file()]
    assert len(runs) == 1 and (runs[0] / "ticks.jsonl").stat().st_size > 0
