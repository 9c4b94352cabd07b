"""Where a batch's trials run: the local process pool (the default) or Ray.

`--engine local` runs trials in `sandbox.simstudy.batch.run_batch`'s pool of spawned
processes, each writing its recording into the folder itself. `--engine ray` makes every trial
a Ray task (`RayEngine`): the task runs the trial into a temporary folder on its worker, reads
the run directory back as bytes (zlib-compressed) and returns them with the trial's row, and
the driver alone
writes the recording under the study's folder, so the workers need no shared file system.

Joining: `ray.init(address=...)` with `--address` (`auto`: the cluster this machine belongs to;
`HOST:PORT`: a head node's GCS address), else `RAY_ADDRESS` when set, else a local Ray on this
machine's cores. The driver ships its own copy of the project's packages (`agents`, `scenes`,
`sandbox`) to the workers as Ray `py_modules`, so every node runs the driver's code; a node
needs only the dependencies (numpy, pymunk, scipy, matplotlib). A worker that dies mid-trial
costs that trial a retry (Ray's `max_retries`); a trial whose workers die `RETRIES + 1` times
becomes an "error" row and the batch goes on.

Ray is the `[ray]` extra; it is imported only here, only when asked for.
"""

from __future__ import annotations

import os
import shutil
import socket
import tempfile
import zlib
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from sandbox.analysis.rows import TrialRow
    from sandbox.simstudy.batch import TrialJob

__all__ = ["ENGINES", "RETRIES", "EngineError", "RayEngine", "make_engine", "write_run"]

ENGINES = ("local", "ray")
RETRIES = 3  # Ray retries of a trial whose worker died (Ray's max_retries)
COMPRESSION = 1  # zlib level of the recordings sent back (ticks.jsonl shrinks about 3x)
PREFETCH = 2  # tasks submitted per concurrent trial, so a worker never waits for the next
RunFiles = dict[str, bytes]


class EngineError(ValueError):
    """An engine that cannot be used (Ray missing, a cluster that does not answer): one line."""


def _import_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise EngineError(
            "--engine ray: Ray is not installed; pip install -e '.[ray]' (or pip install ray)"
        ) from None
    return ray


def project_modules() -> list[str]:
    """The folders of the project's packages this process imports (shipped to Ray workers)."""
    import agents
    import sandbox
    import scenes

    return [str(Path(str(m.__file__)).resolve().parent) for m in (agents, scenes, sandbox)]


def remote_trial(job: TrialJob, task: Callable[[TrialJob], TrialRow] | None = None) -> Any:
    """The body of a Ray task: run `job` into a temporary folder, return (row, run files, each
    file's bytes zlib-compressed).

    The row's `recording` is left as the worker's path; the driver replaces it with where it
    writes the files. `task` runs the job (default `batch.run_job`; tests pass a wrapper).
    """
    from sandbox.simstudy.batch import run_job

    run = task or run_job
    if job.analyse_only or job.spec.out is None:
        return run(job), {}
    with tempfile.TemporaryDirectory(prefix="cotransport_trial_") as tmp:
        row = run(replace(job, spec=job.spec.but(out=tmp)))
        files: RunFiles = {}
        rec = row.get("recording")
        if rec and Path(rec).is_dir():
            for f in sorted(Path(rec).iterdir()):
                if f.is_file():  # zlib level 1: a third of the bytes for ~1 % of a trial's time
                    files[f.name] = zlib.compress(f.read_bytes(), COMPRESSION)
    return row, files


def write_run(root: str | Path, name: str, files: RunFiles) -> Path:
    """Write a run directory `root/NAME` from its files' bytes (a fresh name as `RunRecorder`
    picks one: `NAME_2`, ... when NAME exists), through a temporary folder renamed into place,
    so a kill leaves either the whole recording or none."""
    from agents.recording import slug

    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    base = root / slug(name)
    target, n = base, 1
    while target.exists():
        n += 1
        target = base.with_name(f"{base.name}_{n}")
    tmp = root / f".{target.name}.tmp"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    for file_name, data in files.items():
        (tmp / file_name).write_bytes(data)
    tmp.replace(target)
    return target


def probe(address: str, label: str = "", timeout_s: float = 5.0) -> None:
    """Refuse at once a `HOST:PORT` (or `ray://HOST:PORT`) where nothing listens, instead of
    letting Ray retry for minutes; `auto` is left to Ray.

    Raises:
        EngineError: not `auto` or HOST:PORT, or nothing answers within `timeout_s` s.
    """
    label = label or f"--address {address}"
    if address == "auto":
        return
    host, _, port = address.removeprefix("ray://").rpartition(":")
    if not host or not port.isdigit():
        raise EngineError(f"{label}: expected auto or HOST:PORT")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=timeout_s).close()
    except OSError as exc:
        why = exc.strerror or type(exc).__name__
        raise EngineError(
            f"{label}: no Ray cluster answers there ({why}); start one with "
            "`ray start --head` or check RAY_ADDRESS"
        ) from None


def _error_row(job: TrialJob, cause: str) -> TrialRow:
    return {"key": job.key, "seed": job.spec.seed, "outcome": "error", "cause": cause}


class RayEngine:
    """Trials as Ray tasks; results and recordings come back to this process.

    Args:
        address: `auto`, `HOST:PORT`, or None (`RAY_ADDRESS` if set, else a local Ray).
        init: extra `ray.init` arguments for a local Ray (`num_cpus`, `include_dashboard`).
    """

    name = "ray"

    def __init__(self, address: str | None = None, **init: Any) -> None:
        self.address, self.init_kwargs = address, init
        self.ray: Any = None
        self.started_here = False
        self.returned_bytes = 0  # recordings sent back so far (bench/sweep.py)

    def start(self) -> RayEngine:
        """Import Ray and join (or start) the cluster; reuses a session already started."""
        address = self.address or os.environ.get("RAY_ADDRESS") or None
        label = f"--address {address}" if self.address else f"RAY_ADDRESS={address}"
        if address is not None:
            probe(address, label)
        ray = self.ray = _import_ray()
        if ray.is_initialized():
            return self
        kwargs: dict[str, Any] = {
            "runtime_env": {"py_modules": project_modules(), "excludes": ["__pycache__"]},
            "log_to_driver": False,
            "logging_level": "ERROR",
        }
        if address is None:  # a local Ray, on the loopback interface only
            kwargs.update(
                {"include_dashboard": False, "_node_ip_address": "127.0.0.1", **self.init_kwargs}
            )
        try:
            ray.init(address=address, **kwargs)
        except Exception as exc:  # ConnectionError, TimeoutError, ValueError from Ray
            where = label if address else "--engine ray"
            text = " ".join(str(exc).split())[:200]
            raise EngineError(
                f"{where}: cannot start or reach a Ray cluster ({type(exc).__name__}: {text})"
            ) from None
        self.started_here = True
        # Ray prints its notices of dead workers to stdout, where `rollout --json` writes its
        # rows; a death is a retry here, or an "error" row once the retries are spent
        if hasattr(ray, "_private") and hasattr(ray._private.worker, "_worker_logs_enabled"):
            ray._private.worker._worker_logs_enabled = False
        return self

    def cpus(self) -> int:
        """CPUs of the cluster (the default number of trials at once)."""
        return max(1, int(self.start().ray.cluster_resources().get("CPU", 1)))

    def stop(self) -> None:
        """Shut down the Ray session if this engine started it."""
        if self.started_here and self.ray is not None:
            self.ray.shutdown()
            self.started_here = False

    def run(
        self,
        jobs: Sequence[TrialJob],
        n_jobs: int,
        on_row: Callable[[TrialRow], None] | None = None,
        task: Callable[[TrialJob], TrialRow] | None = None,
    ) -> list[TrialRow]:
        """Run `jobs` with at most `n_jobs` at once (0: every CPU); rows in job order.

        Each finished trial's recording is written under its `spec.out` by `write_run` before
        `on_row` sees the row. Ctrl-C cancels the tasks in flight and re-raises.
        """
        ray = self.start().ray
        remote = ray.remote(num_cpus=1, max_retries=RETRIES)(remote_trial)
        width = max(1, n_jobs or self.cpus()) * PREFETCH
        rows: list[TrialRow | None] = [None] * len(jobs)
        pending: dict[Any, int] = {}
        queue = iter(range(len(jobs)))
        try:
            while True:
                while len(pending) < width and (i := next(queue, None)) is not None:
                    pending[remote.remote(jobs[i], task)] = i
                if not pending:
                    break
                done, _ = ray.wait(list(pending), num_returns=1)
                for ref in done:
                    i = pending.pop(ref)
                    rows[i] = self._collect(ray, ref, jobs[i])
                    if on_row:
                        on_row(rows[i])  # type: ignore[arg-type]
        except BaseException:
            for ref in pending:
                ray.cancel(ref, force=True)
            raise
        return [r for r in rows if r is not None]

    def _collect(self, ray: Any, ref: Any, job: TrialJob) -> TrialRow:
        """The row of a finished task, its recording written here."""
        try:
            row, files = ray.get(ref)
        except ray.exceptions.RayError as exc:
            text = " ".join(str(exc).split())[:160]
            return _error_row(
                job, f"{type(exc).__name__}: the trial's worker died {RETRIES + 1} times: {text}"
            )
        if files:
            assert job.spec.out is not None
            self.returned_bytes += sum(len(b) for b in files.values())
            plain = {name: zlib.decompress(data) for name, data in files.items()}
            row["recording"] = str(write_run(job.spec.out, job.spec.name or job.key, plain))
        elif not job.analyse_only and row.get("recording"):
            row["recording"] = None  # the worker's folder is gone
        return row


def make_engine(name: str, address: str | None = None) -> RayEngine | None:
    """The engine named `name` ("local": None, the process pool; "ray": a `RayEngine`)."""
    if name not in ENGINES:
        raise EngineError(f"--engine {name!r}: expected one of {', '.join(ENGINES)}")
    if address and name != "ray":
        raise EngineError(f"--address {address}: only with --engine ray")
    return RayEngine(address) if name == "ray" else None
