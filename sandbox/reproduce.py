"""Re-simulate a recording and compare it tick by tick with the original.

`resimulate(run_dir, out)` runs the recorded trial again: the scene stored in meta.json, the
same start, seed, robot spec, world and loop configuration and overrides, and as the person a
`ReplayPerson` giving the recorded commands. `compare_runs(a, b)` then compares the two
ticks.jsonl files line by line and field by field at the recorder's precision (both are
written by the same recorder, so equal states give equal text). Timing entries of the decision
info (`plan_ms` and other `*_ms` keys: wall-clock measurements) are not compared.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from agents.recording import RecordingError, read_meta, read_tick_rows

TIMING_KEYS = ("plan_ms",)
FIELDS = ("i", "t", "obs", "u", "h", "d", "truth", "agent", "ev", "outcome")


@dataclass(frozen=True)
class Mismatch:
    """The first difference: tick index, time, field path, recorded and re-simulated values."""

    tick: int
    t: float | None
    field: str
    recorded: Any
    resimulated: Any

    def __str__(self) -> str:
        when = "" if self.t is None else f" (t = {self.t:.6f} s)"
        return (
            f"tick {self.tick}{when}: {self.field} differs: recorded {self.recorded!r}, "
            f"re-simulated {self.resimulated!r}"
        )


def _timing(key: str) -> bool:
    return key in TIMING_KEYS or key.endswith("_ms")


def _diff(a: Any, b: Any, path: str) -> tuple[str, Any, Any] | None:
    """First difference between two JSON values, as (path, a, b); None if equal."""
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if _timing(k):
                continue
            if k not in a or k not in b:
                return f"{path}.{k}", a.get(k, "<missing>"), b.get(k, "<missing>")
            d = _diff(a[k], b[k], f"{path}.{k}")
            if d:
                return d
        return None
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return f"{path} (length)", len(a), len(b)
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            d = _diff(x, y, f"{path}[{i}]")
            if d:
                return d
        return None
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return None
    return None if a == b and isinstance(a, bool) == isinstance(b, bool) else (path, a, b)


def compare_runs(
    recorded: str | Path, resimulated: str | Path, columns: list[str] | None = None
) -> tuple[int, Mismatch | None]:
    """(ticks compared, first mismatch or None) between two run directories."""
    a, b = read_tick_rows(recorded), read_tick_rows(resimulated)
    for n, (ra, rb) in enumerate(zip(a, b, strict=False)):
        for f in FIELDS:
            d = _diff(ra.get(f, "<missing>"), rb.get(f, "<missing>"), f)
            if d is not None:
                path, va, vb = d
                if columns and path.startswith("obs["):
                    j = int(path[4:].split("]")[0])
                    if j < len(columns):
                        path = f"{path} ({columns[j]})"
                return n, Mismatch(int(ra.get("i", n)), ra.get("t"), path, va, vb)
    if len(a) != len(b):
        n = min(len(a), len(b))
        last = (a if len(a) > n else b)[n]
        return n, Mismatch(
            int(last.get("i", n)), last.get("t"), "ticks (the run length)", len(a), len(b)
        )
    return len(a), None


# world settings that are the scene's since (older recordings hold them in meta["world"]; the
# recorded-scene reader takes them from there)
MOVED_TO_SCENE = ("base_size", "person_radius")


def resimulate(run_dir: str | Path, out: str | Path) -> Path:
    """Run the recorded trial again with the replayed person; returns the new run directory."""
    from agents.humans.replay import ReplayConfig, ReplayPerson
    from agents.spec import TrialSpec
    from sandbox.trial import build_trial
    from scenes.recorded import scene_from_record

    run_dir = Path(run_dir)
    meta = read_meta(run_dir)
    try:
        robot = meta["robot"]["spec"]
        start, seed = meta["start"], int(meta["seed"])
        loop = dict(meta["loop"])
    except (KeyError, TypeError, ValueError) as exc:
        what = f"missing {exc}" if isinstance(exc, KeyError) else str(exc)
        raise RecordingError(
            f"{run_dir / 'meta.json'}: expected robot.spec, start, seed and loop as recorded "
            f"({what})"
        ) from None
    scene = scene_from_record(meta, str(run_dir / "meta.json"))
    overrides = {s: dict(t) for s, t in (meta.get("overrides") or {}).items()}
    world = {k: v for k, v in (meta.get("world") or {}).items() if k not in MOVED_TO_SCENE}
    overrides["world"] = {**overrides.get("world", {}), **world}
    overrides["loop"] = {**overrides.get("loop", {}), **loop}
    spec = TrialSpec(
        scene=scene.source or scene.name,
        start=start,
        robot=robot,
        human=f"replay:{run_dir}",
        seed=seed,
        max_time=float(loop.get("max_time", 60.0)),
        out=str(out),
        overrides=overrides,
        debug=bool(meta.get("debug", False)),
        name=f"check_{run_dir.name}",
    )
    human = ReplayPerson(ReplayConfig(str(run_dir)))
    result = build_trial(spec, scene=scene, human=human).run()
    assert result.recording is not None
    return Path(result.recording)
