"""The live bag of `main.py robot --bag`: written while the trial runs, it survives a crash with
all but the last second, and a bag whose writer never closed imports."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rosbags")

from agents.recording import load_recording, read_meta, read_tick_rows  # noqa: E402
from agents.spec import TrialSpec  # noqa: E402
from sandbox.bags.importer import import_bag  # noqa: E402
from sandbox.trial import build_trial  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "SDL_VIDEODRIVER": "dummy", "SDL_AUDIODRIVER": "dummy"}


def test_a_killed_robot_trial_keeps_its_bag_but_the_last_second(tmp_path: Path) -> None:
    out = tmp_path / "rec"
    cmd = [
        sys.executable,
        "-u",
        "main.py",
        "robot",
        "--driver",
        "fake",
        "--speed",
        "1",
        "--max-time",
        "60",
        "--inject",
        "runstop@3+1",
        "--out",
        str(out),
        "--bag",
    ]
    proc = subprocess.Popen(
        cmd,
        cwd=ROOT,
        env=ENV,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    seen = None
    try:
        assert proc.stdout is not None
        deadline = time.monotonic() + 60
        for line in proc.stdout:  # the console prints each event as it happens
            if "runstop pressed" in line:
                seen = float(line.split()[0])  # s of trial time the process has reached
                break
            assert time.monotonic() < deadline, "the trial did not get to its runstop"
    finally:
        proc.send_signal(signal.SIGKILL)  # a crash: nothing is closed
        proc.wait(timeout=30)
    assert seen is not None and seen >= 3.0
    (run,) = out.iterdir()
    assert not (run / "bag" / "metadata.yaml").exists()  # the writer never closed
    (back,) = import_bag(run / "bag", tmp_path / "imported")
    rec = load_recording(back)
    assert rec.meta["import"]["partial"] and rec.outcome is None
    assert rec.t[-1] >= seen - 1.0  # all but the last second
    # what the bag kept is what the run directory kept
    mine = load_recording(run)
    n = min(len(rec.t), len(mine.t))
    assert np.array_equal(rec.t[:n], mine.t[:n])
    assert np.array_equal(rec.robot_cmd[:n], mine.robot_cmd[:n])
    np.testing.assert_allclose(rec.obs[:n], mine.obs[:n], rtol=0, atol=1.5e-6)


WRITE_AND_DIE = """
import os, sys
from agents.recording import read_meta, read_tick_rows
from sandbox.bags.writer import BagWriter
run, bag, storage = sys.argv[1:4]
rows = read_tick_rows(run)
w = BagWriter(bag, read_meta(run), storage)
w.open()
for row in rows[:100]:
    w.write_row(row)
w.flush()
for row in rows[100:130]:
    w.write_row(row)
os._exit(1)
"""


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_a_bag_whose_writer_died_imports_what_was_flushed(tmp_path: Path, storage: str) -> None:
    spec = TrialSpec(robot="icmpc", max_time=4.0, out=str(tmp_path), name="run")
    run = Path(build_trial(spec).run().recording or "")
    bag = tmp_path / "bag"
    subprocess.run(
        [sys.executable, "-c", WRITE_AND_DIE, str(run), str(bag), storage],
        cwd=ROOT,
        env=ENV,
        check=False,
        timeout=60,
    )
    assert bag.is_dir() and not (bag / "metadata.yaml").exists()
    (back,) = import_bag(bag, tmp_path / "imported")
    rec = load_recording(back)
    rows = read_tick_rows(run)
    assert len(rec.t) == 100 and rec.t[-1] == rows[99]["t"]
    assert rec.meta["import"]["partial"] and rec.meta["seed"] == read_meta(run)["seed"]
