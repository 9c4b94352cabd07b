"""One imported trial (`Trial`) and how it becomes a run directory (`write_run`).

The ticks are written by `agents.recording.RunRecorder`, so the run directory is exactly what
the readers (`load_recording`, `replay`, the `replay:` person, the study's metrics) expect. The
observation, commands and truth of each tick are the bag's samples in force at the tick (see
`sandbox.bags.importer`); `truth` holds the stick's pose (map → base_link ∘ base_link →
object_center) and the runstop, nothing else.
"""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from agents.geometry import compose
from agents.recording import RunRecorder
from agents.types import Event, HumanCommand, Observation, Outcome, RobotCommand, Tick
from sandbox.bags import layout
from sandbox.bags.tracks import Track, Tracks, at
from scenes.model import Scene


def values(track: Track, ticks: np.ndarray) -> np.ndarray:
    """The samples `(m, k)` of `track` in force at each tick (ns): the latest stamped at or
    before it (the first sample before any; the importer starts trials after every first)."""
    return np.asarray(track.v)[np.maximum(at(track, ticks), 0)]


def ages(track: Track, ticks: np.ndarray) -> np.ndarray:
    """Age (m,) s of the sample of `track` in force at each tick."""
    return (ticks - track.ns[np.maximum(at(track, ticks), 0)]) / 1e9


class Trial:
    """One trial to write: meta, scene, tick stamps (ns), per-tick data, decisions, ending."""

    def __init__(self, tracks: Tracks, meta: dict[str, Any], scene: Scene, ticks: np.ndarray):
        self.tracks, self.meta, self.scene, self.ticks = tracks, meta, scene, ticks
        self.decisions: dict[int, dict[str, Any]] = {}  # tick index -> decision info
        self.events: dict[int, list[Event]] = {}  # tick index -> events
        self.outcome: Outcome | None = None
        self.wrist: np.ndarray = np.zeros(len(ticks))  # (n,) rad
        self.h: np.ndarray = np.zeros((len(ticks), 2))  # (n, 2) m/s, the person's commands
        self.robot = values(tracks.tf[layout.TF_ROBOT], ticks)  # (n, 3)
        self.stick = compose(self.robot, values(tracks.tf[layout.TF_OBJECT], ticks))  # (n, 3)

    @property
    def t(self) -> np.ndarray:
        """Tick times (n,), s from the first tick, to 1 ns."""
        return np.round((self.ticks - self.ticks[0]) / 1e9, 9)


def _rate(ns: np.ndarray) -> float | None:
    d = np.diff(ns)
    d = d[d > 0]
    return round(1e9 / float(np.median(d)), 3) if d.size else None


def study_meta(trial: Trial, segment: int) -> dict[str, Any]:
    """meta.json of a trial from a bag of the study's layout (what it lacks marked so)."""
    tracks, scene = trial.tracks, trial.scene
    topics = tracks.contents.topics
    if layout.VRNN_PATH in topics:
        algo, label = "vrnn", "VRNN"
    elif layout.PMF in topics:
        algo, label = "icmpc", "IC-MPC"
    else:
        algo, label = "vanilla", "Vanilla-MPC"
    x, y = trial.robot[0, :2]
    start = min(scene.starts, key=lambda s: np.hypot(s.tf_map_robot[0] - x, s.tf_map_robot[1] - y))
    cmd_ns = tracks.cmd.ns[(tracks.cmd.ns >= trial.ticks[0]) & (tracks.cmd.ns <= trial.ticks[-1])]
    sources = {
        "h": f"{layout.HUMAN_TWIST} (the person's measured velocity)",
        "wrist_yaw": "the heading of base_link → object_center, within the scene's wrist limits",
        "decided": f"the ticks a new {layout.CMD_VEL} arrived",
        "agent": layout.PMF if tracks.pmf is not None else None,
        "outcome": "judged from motion capture (goal, out_of_bounds) or the runstop",
        "start": "the scene's start nearest to the first map → base_link",
    }
    missing = [
        "world",
        "seed",
        "the robot's configuration",
        "the person's commands",
        "truth other than the stick pose and the runstop",
        "decision info other than the belief",
    ]
    return {
        "kind": "bag",
        "scene": asdict(scene),
        "start": start.name,
        "seed": None,
        "robot": {"spec": algo, "name": algo, "algorithm": label, "config": {}},
        "human": {"spec": f"bag:{layout.HUMAN}", "name": layout.HUMAN, "config": {}},
        "loop": {"control_hz": _rate(cmd_ns), "tick_hz": _rate(trial.ticks)},
        "import": import_entry(tracks, trial.ticks, segment, sources, missing),
    }


def import_entry(
    tracks: Tracks, ticks: np.ndarray, segment: int | None, sources: dict, missing: list
) -> dict[str, Any]:
    """meta["import"]: where the run came from and what its bag lacked."""
    c = tracks.contents
    return {
        "bag": str(c.path),
        "storage": c.storage,
        "partial": c.partial,
        "segment": segment,
        "t0_ns": int(ticks[0]),
        "stamp_minus_log_ns": tracks.offset_ns,
        "heading_jumps": tracks.heading_jumps,
        "sources": sources,
        "missing": missing,
    }


def write_run(root: Path, name: str, trial: Trial) -> Path:
    """Write `trial` as the run directory `root/name` with RunRecorder; returns its path."""
    tr, ticks, t = trial.tracks, trial.ticks, trial.t
    human = values(tr.tf[layout.TF_HUMAN], ticks)
    odom, cmd, hv = values(tr.odom, ticks), values(tr.cmd, ticks), values(tr.human_v, ticks)
    odom_age = ages(tr.odom, ticks)
    mocap_age = np.maximum(ages(tr.human_v, ticks), ages(tr.tf[layout.TF_HUMAN], ticks))
    runstop = values(tr.runstop, ticks)[:, 0] > 0.5
    rec = RunRecorder(root, name, debug=True)  # keep all the bag holds
    rec.open(trial.meta)
    last = len(ticks) - 1
    for k in range(len(ticks)):
        obs = Observation(
            t=float(t[k]),
            tf_map_robot=tuple(float(x) for x in trial.robot[k]),  # type: ignore[arg-type]
            v_robot=(float(odom[k, 0]), float(odom[k, 1])),
            wrist_yaw=float(trial.wrist[k]),
            tf_map_human=tuple(float(x) for x in human[k]),  # type: ignore[arg-type]
            v_map_human=(float(hv[k, 0]), float(hv[k, 1])),
            odom_age=float(odom_age[k]),
            mocap_age=float(mocap_age[k]),
        )
        info = trial.decisions.get(k)
        truth = {"stick": tuple(float(x) for x in trial.stick[k]), "runstop": int(runstop[k])}
        rec.write(
            Tick(
                k,
                float(t[k]),
                obs,
                RobotCommand(float(cmd[k, 0]), float(cmd[k, 1])),
                HumanCommand(float(trial.h[k, 0]), float(trial.h[k, 1])),
                info is not None,
                info or {},
                truth,
                tuple(trial.events.get(k, ())),
                trial.outcome if k == last else None,
            )
        )
    rec.close(trial.outcome)
    assert rec.path is not None
    return rec.path
