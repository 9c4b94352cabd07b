"""`--engine ray`: the same trials as the local pool, recordings back on the driver, retries.

One local Ray (2 CPUs, no dashboard) serves every test of this module.
"""

from __future__ import annotations

import functools
import json
import os
import re
import shutil
import sys
import threading
import time
from pathlib import Path

import pytest

ray = pytest.importorskip("ray", reason="Ray is not installed (pip install -e '.[ray]')")

from agents.recording import slug  # noqa: E402
from agents.spec import TrialSpec  # noqa: E402
from sandbox.cli import main  # noqa: E402
from sandbox.simstudy.batch import TrialJob, rollout_jobs, run_job  # noqa: E402
from sandbox.simstudy.engine import RETRIES, RayEngine  # noqa: E402

STUDY = ["study", "--robots", "icmpc,vanilla", "--participants", "1", "--max-time", "3"]
WALL_CLOCK = ("wall_time_s", "plan_ms_median", "plan_ms_p99", "deadline_misses")


@pytest.fixture(scope="module")
def engine() -> RayEngine:  # type: ignore[misc]
    """A local Ray for the module, its workers running this checkout's code."""
    os.environ.pop("RAY_ADDRESS", None)
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])  # the tasks defined here
    started = RayEngine(num_cpus=2, include_dashboard=False).start()
    yield started
    started.stop()


def _meta(path: Path) -> dict:
    meta = json.loads((path / "meta.json").read_text())
    return {k: v for k, v in meta.items() if k not in ("created", "closed")}


def _ticks(path: Path) -> list[bytes]:
    """ticks.jsonl, byte for byte but for the planning times and the `plan_overrun` events
    they raise on a loaded machine (wall clock; a simulated trial only records them)."""
    out = []
    for line in (path / "ticks.jsonl").read_bytes().splitlines():
        line = re.sub(rb',"plan_ms":[^,}]*', b"", line)
        line = re.sub(rb'\[[^\[\]]*"plan_overrun"[^\[\]]*\],?', b"", line)
        out.append(re.sub(rb',"ev":\[\]', b"", line.replace(b",]", b"]")))
    return out


def _same_recordings(a: Path, b: Path) -> None:
    assert _meta(a) == _meta(b)
    assert _ticks(a) == _ticks(b)


def test_a_study_on_ray_is_the_study_of_the_local_pool(tmp_path: Path, engine: RayEngine) -> None:
    local, remote = tmp_path / "local", tmp_path / "ray"
    assert main([*STUDY, "--jobs", "2", "--quiet", "--out", str(local)]) == 0
    assert main([*STUDY, "--engine", "ray", "--jobs", "2", "--quiet", "--out", str(remote)]) == 0
    rows = {}
    for out in (local, remote):
        trials = json.loads((out / "summary.json").read_text())["trials"]
        rows[out] = [
            {k: v for k, v in t.items() if k not in ("recording", *WALL_CLOCK)}
            | {"metrics": {k: v for k, v in t["metrics"].items() if k not in WALL_CLOCK}}
            for t in trials
        ]
    assert rows[local] == rows[remote] and len(rows[local]) == 6
    assert json.loads((remote / "summary.json").read_text())["timing"]["trials_run"] == 6
    for run in sorted((local / "trials").iterdir()):
        _same_recordings(run, remote / "trials" / run.name)
    assert not list((remote / "trials").glob(".*"))  # no temporary folder left behind


def test_a_sweep_on_ray_writes_the_trials_csv_of_the_local_pool(
    tmp_path: Path, engine: RayEngine
) -> None:
    from test_sweep import SWEEP, rows_of

    local, remote = tmp_path / "local", tmp_path / "ray"
    assert main([*SWEEP, "--out", str(local)]) == 0
    assert main([*SWEEP, "--engine", "ray", "--jobs", "2", "--out", str(remote)]) == 0
    assert rows_of(local) == rows_of(remote) and len(rows_of(local)) == 24
    for row in rows_of(local):
        _same_recordings(local / row["recording"], remote / row["recording"])
    assert json.loads((remote / "summary.json").read_text())["timing"]["engine"] == "ray"


def test_rollout_trials_on_ray_print_the_trials_of_the_local_pool(
    tmp_path: Path, engine: RayEngine, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["rollout", "--robot", "straight", "--max-time", "2", "--trials", "3", "--json"]
    got = {}
    for name in ("local", "ray"):
        capsys.readouterr()
        assert main([*argv, "--engine", name, "--seed", "4", "--out", str(tmp_path / name)]) == 0
        got[name] = sorted(
            (json.loads(line) for line in capsys.readouterr().out.splitlines()),
            key=lambda r: r["seed"],
        )
    assert [r["seed"] for r in got["ray"]] == [4, 5, 6]
    for a, b in zip(got["local"], got["ray"], strict=True):
        assert {k: v for k, v in a.items() if k not in ("recording", *WALL_CLOCK)} == {
            k: v for k, v in b.items() if k not in ("recording", *WALL_CLOCK)
        }
        _same_recordings(Path(a["recording"]), Path(b["recording"]))


def _die_mid_trial(marker_dir: str, victims: tuple[str, ...], always: bool, job: TrialJob):  # type: ignore[no-untyped-def]
    """Run the trial; for a victim, kill this worker once its recording has begun (every
    time when `always`, else only the first time)."""
    marker = Path(marker_dir) / f"died_{job.key}"
    deaths = int(marker.read_text()) if marker.exists() else 0
    if job.key not in victims or (deaths and not always):
        return run_job(job)
    marker.write_text(str(deaths + 1))
    threading.Thread(target=run_job, args=(job,), daemon=True).start()
    deadline = time.monotonic() + 30.0
    while time.monotonic() < deadline and not list(Path(str(job.spec.out)).glob("*/ticks.jsonl")):
        time.sleep(0.005)
    shutil.rmtree(str(job.spec.out), ignore_errors=True)  # the worker's folder: not left behind
    os._exit(1)


def _jobs(out: Path) -> list[TrialJob]:
    spec = TrialSpec(robot="straight", human="committed:left", max_time=2.0, out=str(out))
    return rollout_jobs(spec, 4, "t")


def test_a_worker_that_dies_mid_trial_costs_that_trial_a_retry(
    tmp_path: Path, engine: RayEngine
) -> None:
    jobs = _jobs(tmp_path / "rec")
    task = functools.partial(_die_mid_trial, str(tmp_path), ("1",), False)
    rows = engine.run(jobs, 2, task=task)
    assert (tmp_path / "died_1").read_text() == "1"  # it did die, once
    assert [r["outcome"] for r in rows] == ["timeout"] * 4
    written = sorted(p.name for p in (tmp_path / "rec").iterdir())
    assert written == sorted(slug(str(j.spec.name)) for j in jobs)  # once each, none partial
    alone = run_job(TrialJob(jobs[1].spec.but(out=str(tmp_path / "alone")), "1"))
    _same_recordings(Path(rows[1]["recording"]), Path(str(alone["recording"])))


def test_a_trial_whose_workers_always_die_is_an_error_row_not_the_end(
    tmp_path: Path, engine: RayEngine
) -> None:
    jobs = _jobs(tmp_path / "rec")[:3]
    task = functools.partial(_die_mid_trial, str(tmp_path), ("2",), True)
    rows = engine.run(jobs, 2, task=task)
    assert (tmp_path / "died_2").read_text() == str(RETRIES + 1)
    assert [r["outcome"] for r in rows] == ["timeout", "timeout", "error"]
    assert f"died {RETRIES + 1} times" in rows[2]["cause"]
    written = sorted(p.name for p in (tmp_path / "rec").iterdir())
    assert written == [slug(str(j.spec.name)) for j in jobs[:2]]
