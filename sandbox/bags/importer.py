"""Bags → run directories: `import_bag(bag, out)`.

One tick per map → base_link sample, at its stamp; every other signal is the latest sample
stamped at or before the tick (what the robot had), with `odom_age` and `mocap_age` the ages of
the odometry and of the person's motion-capture samples. t = 0 at the first tick from which
every signal of the study's layout has a sample.

A bag written by this project (it has `/cotransport/meta`) is one trial: its meta, the person's
commands, the wrist yaw, the decision info, the events and the outcome come back from the extras,
so the run directory reads as the original did (the simulator's other ground truth, forces
included, is not in a bag). Any other bag in the study's layout is cut into trials at the
runstop as the released analysis cuts its bags (a stretch not runstopped, kept when it lasts
3 s or more), analysed in `scene` (default: the lab). What it lacks is marked, not invented:
`meta["import"]` lists the sources and what is missing; the person's commands are their
measured velocity; the wrist yaw is read from base_link → object_center; the decisions are the
commands on /stretch/cmd_vel, with the belief from /passing_strategy/pmf when there is one;
the outcome is judged from motion capture as the robot's driver judges it (the stick within the
goal radius: goal; an end outside the workspace: out_of_bounds), else `aborted` when the runstop
ended the trial, else none. Everything is written into a temporary folder and renamed into
place at the end.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from agents.geometry import segment_distance
from agents.recording import slug
from agents.types import Event, Outcome
from sandbox.bags import BagError, layout, staged
from sandbox.bags.reading import read_bag
from sandbox.bags.runs import Trial, import_entry, study_meta, values, write_run
from sandbox.bags.tracks import WANTED, Tracks, at
from scenes.model import Scene

MIN_TRIAL_S = 3.0  # s, shorter stretches between runstops are not trials (released analysis)
LOG_JITTER_NS = 25_000_000  # ns: a message without a header is placed to within this


def import_bag(bag: str | Path, out: str | Path = "recordings", scene: str = "lab") -> list[Path]:
    """Import the bag at `bag` into run directories under `out`; returns their paths.

    Raises:
        BagError: the bag cannot be read, is not in the study's layout, or a destination exists.
    """
    contents = read_bag(bag, WANTED)
    tracks = Tracks.of(contents)
    src = Path(bag).resolve()
    # a live bag sits in its run directory as RUN/bag: name the import after the run
    base = slug(src.stem if src.is_file() else src.parent.name if src.name == "bag" else src.name)
    trials = _own_trial(tracks) if tracks.meta is not None else _study_trials(tracks, scene)
    if not trials:
        raise BagError(f"{bag}: no trial of {MIN_TRIAL_S:g} s or more between runstops")
    names = [base] if len(trials) == 1 else [f"{base}_trial{k}" for k in range(1, len(trials) + 1)]
    dest = Path(out)
    for name in names:
        if (dest / name).exists():
            raise BagError(f"--out {dest}: {dest / name} exists already; expected a new run")
    with staged(dest, ".import-") as tmp:
        written = []
        for name, trial in zip(names, trials, strict=True):
            written.append(write_run(tmp, name, trial))
        done = []
        for name, path in zip(names, written, strict=True):
            path.rename(dest / name)
            done.append(dest / name)
        return done


def _first_complete(tracks: Tracks, ticks: np.ndarray) -> int:
    """Index of the first tick at which every signal of the layout has a sample."""
    needed = [
        tracks.tf[layout.TF_HUMAN],
        tracks.tf[layout.TF_OBJECT],
        tracks.cmd,
        tracks.odom,
        tracks.human_v,
    ]
    first = max(int(tr.ns[0]) for tr in needed)
    return int(np.searchsorted(ticks, first, side="left"))


def _jsonable_info(info: dict[str, Any]) -> dict[str, Any]:
    """Nested number lists as arrays (the recorder keeps those), the rest unchanged."""
    out: dict[str, Any] = {}
    for k, v in info.items():
        if isinstance(v, list):
            try:
                out[k] = np.asarray(v, dtype=float)
            except (TypeError, ValueError):
                out[k] = v
        else:
            out[k] = v
    return out


def _own_trial(tracks: Tracks) -> list[Trial]:
    """A bag written by this project: one trial, its own meta, extras read back."""
    from scenes.recorded import scene_from_record

    assert tracks.meta is not None
    meta = {k: v for k, v in tracks.meta.items() if k not in ("outcome", "closed")}
    scene = scene_from_record(meta, f"{tracks.contents.path}: {layout.META}")
    ticks = tracks.tf[layout.TF_ROBOT].ns
    ticks = ticks[_first_complete(tracks, ticks) :]
    if not len(ticks):
        raise BagError(f"{tracks.contents.path}: no tick at which every study topic has a sample")
    trial = Trial(tracks, meta, scene, ticks)
    trial.h = values(tracks.human_cmd or tracks.human_v, ticks)
    trial.wrist = (
        values(tracks.joints, ticks)[:, 0]
        if tracks.joints is not None
        else _wrist_from_stick(tracks, ticks, scene)
    )
    if tracks.agent is not None:
        for k, info in zip(np.searchsorted(ticks, tracks.agent.ns), tracks.agent.v, strict=True):
            if k < len(ticks):
                trial.decisions[int(k)] = _jsonable_info(info)
    t0 = int(ticks[0])
    for log, _, stamp, kind, cause in tracks.events:
        k = min(int(np.searchsorted(ticks, log)), len(ticks) - 1)
        trial.events.setdefault(k, []).append(Event(round((stamp - t0) / 1e9, 9), kind, cause))
    o = tracks.outcome
    if o is not None:
        trial.outcome = Outcome(str(o["kind"]), str(o["cause"]), float(o["t"]))
    sources = {
        "h": layout.HUMAN_CMD if tracks.human_cmd else f"{layout.HUMAN_TWIST} (measured)",
        "wrist_yaw": layout.JOINTS if tracks.joints else "base_link → object_center",
        "agent": layout.AGENT,
        "events": layout.EVENTS,
        "outcome": layout.OUTCOME,
    }
    missing = ["truth other than the stick pose and the runstop (forces, true poses)"]
    if o is None:
        missing.append("the outcome (the bag ends before the trial did)")
    meta["import"] = import_entry(tracks, ticks, None, sources, missing)
    return [trial]


def _wrist_from_stick(tracks: Tracks, ticks: np.ndarray, scene: Scene) -> np.ndarray:
    """Wrist yaw (n,) rad: the stick's heading in the base frame, within the joint's limits."""
    yaw = values(tracks.tf[layout.TF_OBJECT], ticks)[:, 2]
    lo, hi = scene.wrist_yaw_limits
    return np.where(yaw < lo, yaw + 2 * math.pi, np.where(yaw > hi, yaw - 2 * math.pi, yaw))


def _segments(tracks: Tracks, ticks: np.ndarray) -> list[tuple[int, int, bool]]:
    """(first, end, ended by a runstop) tick index ranges not runstopped, >= MIN_TRIAL_S long."""
    idx = at(tracks.runstop, ticks)
    stopped = np.asarray(tracks.runstop.v)[np.maximum(idx, 0), 0] > 0.5
    out, k, n = [], 0, len(ticks)
    while k < n:
        if stopped[k]:
            k += 1
            continue
        j = k
        while j < n and not stopped[j]:
            j += 1
        if (ticks[j - 1] - ticks[k]) / 1e9 >= MIN_TRIAL_S:
            out.append((k, j, j < n))
        k = j
    return out


def _study_trials(tracks: Tracks, scene_name: str) -> list[Trial]:
    """A bag of the study's layout: one trial per stretch between runstops."""
    from scenes.loader import load_scene

    scene = load_scene(scene_name)
    all_ticks = tracks.tf[layout.TF_ROBOT].ns
    trials = []
    for number, (k0, k1, by_runstop) in enumerate(_segments(tracks, all_ticks), 1):
        ticks = all_ticks[k0:k1]
        ticks = ticks[_first_complete(tracks, ticks) :]
        if len(ticks) < 2 or (ticks[-1] - ticks[0]) / 1e9 < MIN_TRIAL_S:
            continue
        trial = Trial(tracks, {}, scene, ticks)
        trial.h = values(tracks.human_v, ticks)
        trial.wrist = _wrist_from_stick(tracks, ticks, scene)
        _study_decisions(trial)
        _judge(trial, by_runstop)
        trial.meta = study_meta(trial, number)
        trials.append(trial)
    return trials


def _study_decisions(trial: Trial) -> None:
    """Decisions at the ticks a new command arrived; the belief (or VRNN path) then in force."""
    tr, ticks = trial.tracks, trial.ticks
    arrivals = np.searchsorted(ticks, tr.cmd.ns[(tr.cmd.ns > ticks[0]) & (tr.cmd.ns <= ticks[-1])])
    for k in sorted({0, *arrivals.tolist()}):
        info: dict[str, Any] = {}
        near = ticks[k : k + 1] + LOG_JITTER_NS  # the belief published with this command
        if tr.pmf is not None and (j := int(at(tr.pmf, near)[0])) >= 0:
            post = np.asarray(tr.pmf.v[j], dtype=float)
            p = post[post > 0]
            info = {"posterior": post, "entropy_bits": float(-(p * np.log2(p)).sum())}
        if tr.vrnn is not None and (j := int(at(tr.vrnn, ticks[k : k + 1])[0])) >= 0:
            info["plan_xy"], info["plan_frame"] = tr.vrnn.v[j], "object"
        trial.decisions[k] = info


def _judge(trial: Trial, by_runstop: bool) -> None:
    """The outcome from motion capture, as the robot's driver judges it (module docstring)."""
    sc, t = trial.scene, trial.t
    half = 0.5 * sc.stick_length
    for k in range(len(t)):
        ox, oy, oth = trial.stick[k]
        a = (ox - half * math.sin(oth), oy + half * math.cos(oth))
        b = (ox + half * math.sin(oth), oy - half * math.cos(oth))
        if segment_distance(a[0], a[1], b[0], b[1], *sc.goal) <= sc.goal_radius:
            trial.outcome = Outcome("goal", "the stick reached the goal (motion capture)", t[k])
        elif not (sc.workspace.contains(*a) and sc.workspace.contains(*b)):
            trial.outcome = Outcome(
                "out_of_bounds", "the stick left the workspace (motion capture)", t[k]
            )
        if trial.outcome is not None:
            o = trial.outcome
            trial.events.setdefault(k, []).append(Event(round(o.t, 9), o.kind, o.cause))
            return
    if by_runstop:
        cause = "the runstop was pressed before the stick reached the goal"
        trial.outcome = Outcome("aborted", cause, round(float(t[-1]), 9))
        trial.events.setdefault(len(t) - 1, []).append(Event(trial.outcome.t, "aborted", cause))
