"""Re-simulate a recording and compare it tick by tick with the original.

`resimulate(run_dir, out)` runs the recorded trial again: the scene stored in meta.json, the
same start, seed, robot spec, world and loop configuration and overrides, and as the person a
`ReplayPerson` giving the recorded commands (on the fake robot: the fake lab's own seeded
person, noise and virtual clock, rebuilt by `build_robot_session`). What came from outside the
simulation is replayed from the recording, so it is decided the same way again:

* live tuning (`tune_<field>` entries of a plan's decision info, written by
  `sandbox.ui.tuning.TunedAgent` at the plan where a change took effect) goes through the same
  wrapper at the same plan;
* plan deadlines: the recorded `plan_overrun` events are given again at their ticks and the
  re-simulation's own planning times are not judged (`ReplayedDeadlines`), so a loaded machine
  neither fails a check nor, where overruns are enforced (the fake robot), changes its course;
* an ending from outside (`aborted`, `error`: a new trial, a closed window, Ctrl-C, the
  operator's q) ends the re-simulation at the same tick with the same outcome.

`compare_runs(a, b)` then compares the two ticks.jsonl files line by line and field by field at
the recorder's precision (both are written by the same recorder, so equal states give equal
text). Timing entries of the decision info (`plan_ms` and other `*_ms` keys: wall-clock
measurements) are not compared. `why_not(meta)` is the one line saying why a recording cannot
be re-simulated (a real robot, an imported bag), or None.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from agents.recording import RecordingError, read_meta, read_tick_rows
from agents.safety import SafetyLayer
from agents.types import Event, Observation

if TYPE_CHECKING:
    from agents.runner import EpisodeRunner
    from agents.spec import TrialSpec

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
ENDED_FROM_OUTSIDE = ("aborted", "error")  # outcomes the simulation did not decide
TUNE_PREFIX = "tune_"


class NotResimulable(RecordingError):
    """A recording that cannot be re-simulated; the message says why in one line."""


def why_not(meta: dict[str, Any]) -> str | None:
    """Why the recording of `meta` cannot be re-simulated (one line), or None when it can."""
    kind = meta.get("kind")
    driver = meta.get("driver")
    driver = driver if isinstance(driver, dict) else {}
    if kind == "bag":
        return "imported from a ROS 2 bag: no seed, robot configuration or person's commands"
    if kind == "robot" and driver.get("kind") != "fake":
        return "recorded on a real robot: nothing to re-simulate"
    return None


class ReplayedDeadlines(SafetyLayer):
    """The safety layer of a re-simulation: plan deadlines are decided by the recording.

    `overruns` maps a tick index to the cause of the `plan_overrun` event recorded there; the
    event is given again at that tick (and, with `overrun = "enforce"`, the robot stops until
    the next plan, as it did), while this machine's own planning times are not judged.
    """

    def __init__(self, config: Any, overruns: dict[int, str]) -> None:
        super().__init__(config)
        self.overruns = dict(overruns)
        self._tick = -1

    def reset(self, scene: Any, tick_hz: float) -> None:
        """Start the trial again from tick 0."""
        super().reset(scene, tick_hz)
        self._tick = -1

    def filter(self, obs: Observation, cmd: Any, info: Any) -> Any:
        """The recorded deadline of this tick, then the layer as it ran."""
        self._tick += 1
        return super().filter(obs, cmd, info)

    def _judge_decision(self, obs: Observation, loop: Any, events: list[Event]) -> dict[str, str]:
        untimed = {**loop, "plan_ms": None, "decision": {}}
        faults = super()._judge_decision(obs, untimed, events)
        cause = self.overruns.get(self._tick)
        if cause is not None:
            events.append(Event(obs.t, "plan_overrun", cause))
            if self.config.overrun == "enforce":
                faults["plan_overrun"] = cause.rsplit(" (", 1)[0]
        return faults


@dataclass
class Recorded:
    """What a re-simulation replays from the recording: tuning by plan number, the ticks of
    the plan overruns, and an ending from outside (tick index, kind, cause) or None."""

    tuning: dict[int, dict[str, float]]
    overruns: dict[int, str]
    ending: tuple[int, str, str] | None


def read_recorded(run_dir: str | Path) -> Recorded:
    """The tuning, overruns and outside ending of the recording in `run_dir`."""
    tuning: dict[int, dict[str, float]] = {}
    overruns: dict[int, str] = {}
    ending = None
    plans = 0
    for n, row in enumerate(read_tick_rows(run_dir)):
        i = int(row.get("i", n))
        for ev in row.get("ev") or ():
            if isinstance(ev, list) and len(ev) >= 3 and ev[1] == "plan_overrun":
                overruns[i] = str(ev[2])
        out = row.get("outcome")
        if isinstance(out, list) and out and out[0] in ENDED_FROM_OUTSIDE:
            ending = (i, str(out[0]), str(out[1]) if len(out) > 1 else "")
        if row.get("d"):
            agent = row.get("agent") or {}
            changes = {
                k[len(TUNE_PREFIX) :]: float(v)
                for k, v in agent.items()
                if k.startswith(TUNE_PREFIX) and isinstance(v, int | float)
            }
            if changes:
                tuning[plans] = changes
            plans += 1
    return Recorded(tuning, overruns, ending)


def _spec_from_meta(run_dir: Path, meta: dict[str, Any], out: str | Path) -> TrialSpec:
    from agents.spec import TrialSpec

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
    overrides = {s: dict(t) for s, t in (meta.get("overrides") or {}).items()}
    return TrialSpec(
        start=start,
        robot=robot,
        seed=seed,
        max_time=float(loop.get("max_time", 60.0)),
        out=str(out),
        overrides=overrides,
        debug=bool(meta.get("debug", False)),
        name=f"check_{run_dir.name}",
    )


def _sim_runner(run_dir: Path, meta: dict[str, Any], spec: TrialSpec) -> EpisodeRunner:
    from agents.humans.replay import ReplayConfig, ReplayPerson
    from sandbox.trial import build_trial
    from scenes.recorded import scene_from_record

    scene = scene_from_record(meta, str(run_dir / "meta.json"))
    overrides = dict(spec.overrides)
    world = {k: v for k, v in (meta.get("world") or {}).items() if k not in MOVED_TO_SCENE}
    if meta.get("world") and "goal_wait" not in meta["world"]:
        world["goal_wait"] = 0.0  # recorded before the robot's stop ended trials: the old rule
    overrides["world"] = {**overrides.get("world", {}), **world}
    overrides["loop"] = {**overrides.get("loop", {}), **dict(meta["loop"])}
    spec = spec.but(
        scene=scene.source or scene.name, human=f"replay:{run_dir}", overrides=overrides
    )
    human = ReplayPerson(ReplayConfig(str(run_dir)))
    return build_trial(spec, scene=scene, human=human)


def _fake_runner(run_dir: Path, meta: dict[str, Any], spec: TrialSpec) -> EpisodeRunner:
    from agents.stretch.session import build_robot_session
    from scenes.recorded import scene_from_record

    driver = meta["driver"]
    scene = scene_from_record(meta, str(run_dir / "meta.json"))
    person = driver.get("person") or (meta.get("human") or {}).get("spec") or "committed:left"
    spec = spec.but(
        scene=scene.source or scene.name,
        human=str(person),
        driver="fake",
        dry_run=bool(driver.get("dry_run", False)),
        inject=tuple(driver.get("inject") or ()),
    )
    return build_robot_session(spec, scene=scene).runner


def resimulate(run_dir: str | Path, out: str | Path) -> Path:
    """Run the recorded trial again (see the module's docstring); the new run directory.

    Raises:
        NotResimulable: a recording of a real robot or an imported bag (`why_not`).
        RecordingError: a meta.json without the fields a re-simulation needs.
    """
    from sandbox.ui.tuning import TunedAgent

    run_dir = Path(run_dir)
    meta = read_meta(run_dir)
    reason = why_not(meta)
    if reason is not None:
        raise NotResimulable(f"{run_dir}: {reason}")
    spec = _spec_from_meta(run_dir, meta, out)
    fake = meta.get("kind") == "robot"
    runner = (_fake_runner if fake else _sim_runner)(run_dir, meta, spec)
    recorded = read_recorded(run_dir)
    if recorded.tuning:
        runner.agent = TunedAgent(runner.agent, schedule=recorded.tuning)
    if isinstance(runner.safety, SafetyLayer):
        runner.safety = ReplayedDeadlines(runner.safety.config, recorded.overruns)
    ending = recorded.ending

    def end_as_recorded(tick: Any) -> None:
        if ending is not None and tick.i + 1 >= ending[0]:
            runner.abort(ending[1], ending[2])

    result = runner.run(on_tick=end_as_recorded)
    assert result.recording is not None
    return Path(result.recording)
