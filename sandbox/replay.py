"""A recording as a sequence of `Tick`s, for the replay viewer and the video writer (no pygame).

`ReplayTrack(load_recording(run_dir))` rebuilds the scene from `meta.json`, the observation,
commands and truth of every tick, and the latest decision info at each tick (rollouts only when
the run was recorded with `--debug`). Strategy labels, which the recorder does not keep (they
are strings), are rebuilt from the number of obstacles.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from agents.recording import Recording, RecordingError
from agents.types import HumanCommand, Observation, Outcome, RobotCommand, Tick
from scenes.recorded import scene_from_record


def _strategy_labels(m: int) -> tuple[str, ...]:
    from agents.icmpc import winding

    return tuple(winding.strategy_label(s) for s in winding.strategies(m))


def _entry(value: Any) -> dict[str, Any]:
    """A robot or person entry of meta.json as a dict (an empty one when it is not a table)."""
    return value if isinstance(value, dict) else {}


class ReplayTrack:
    """Random access to the ticks of a recording."""

    def __init__(self, rec: Recording) -> None:
        if len(rec.t) == 0:
            raise RecordingError(f"{rec.path}: ticks.jsonl: expected at least one tick")
        self.rec = rec
        self.scene = scene_from_record(rec.meta)
        self.t = rec.t
        self.n = len(rec.t)
        robot = _entry(rec.meta.get("robot"))
        human = _entry(rec.meta.get("human"))
        # labels for the banner only: a recording whose entries are odd still replays
        self.robot = str(robot.get("spec", robot.get("name", "?")))
        self.person = str(human.get("spec", "?"))
        cfg = robot.get("config") or {}
        self.profile = cfg.get("profile") if isinstance(cfg, dict) else None
        self.plan_dt = float(cfg.get("dt", 0.25)) if isinstance(cfg, dict) else 0.25
        self.labels = _strategy_labels(len(self.scene.obstacles))
        self.stick_xy = self._stick_xy()
        h = rec.agent.get("entropy_bits")
        self.entropy = None if h is None or h.ndim != 1 else h

    def _stick_xy(self) -> np.ndarray:
        """Stick centre `(n, 2)` m: the truth when recorded, else from the observation."""
        s = self.rec.truth.get("stick")
        if s is not None and s.ndim == 2 and s.shape[1] >= 2 and np.isfinite(s[:, :2]).all():
            return s[:, :2]
        from agents.geometry import stick_pose

        cols = list(self.rec.meta["columns"]["obs"])
        o = self.rec.obs
        pose = o[:, [cols.index("robot_x"), cols.index("robot_y"), cols.index("robot_th")]]
        yaw = o[:, cols.index("wrist_yaw")]
        sc = self.scene
        return stick_pose(pose, np.asarray(sc.wrist_xy), yaw, sc.stick_length)[:, :2]

    @property
    def duration(self) -> float:
        """Time of the last tick, s."""
        return float(self.t[-1])

    def index_at(self, t: float) -> int:
        """The last tick at or before time `t` (s), clipped to the recording."""
        return int(np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, self.n - 1))

    def decision_index(self, i: int) -> int:
        """Row of `rec.agent` holding the decision in force at tick `i` (-1: none yet)."""
        return int(np.searchsorted(self.rec.agent_t, self.t[i], side="right") - 1)

    def info(self, i: int) -> dict[str, Any]:
        """The decision info in force at tick `i` (arrays; NaN-only entries left out)."""
        j = self.decision_index(i)
        out: dict[str, Any] = {}
        if j < 0:
            return out
        for k, arr in self.rec.agent.items():
            v = arr[j]
            if np.ndim(v) == 0:
                if np.isfinite(v):
                    out[k] = float(v)
            elif np.isfinite(v).any():
                out[k] = v
        post = out.get("posterior")
        if post is not None and "strategies" not in out and np.size(post) == len(self.labels):
            out["strategies"] = self.labels
        return out

    def tick(self, i: int) -> Tick:
        """Tick `i` rebuilt from the recording."""
        i = int(np.clip(i, 0, self.n - 1))
        rec = self.rec
        obs = Observation.from_row(float(self.t[i]), [float(x) for x in rec.obs[i]])
        truth: dict[str, float | tuple[float, ...]] = {}
        for k, arr in rec.truth.items():
            v = arr[i]
            if np.ndim(v) == 0:
                if np.isfinite(v):
                    truth[k] = float(v)
            elif np.isfinite(v).all():
                truth[k] = tuple(float(x) for x in np.ravel(v))
        outcome: Outcome | None = rec.outcome if i == self.n - 1 else None
        u, h = rec.robot_cmd[i], rec.human_cmd[i]
        return Tick(
            i,
            float(self.t[i]),
            obs,
            RobotCommand(float(u[0]), float(u[1])),
            HumanCommand(float(h[0]), float(h[1])),
            bool(rec.decided[i]),
            self.info(i),
            truth,
            (),
            outcome,
        )

    def trail(self, i: int) -> np.ndarray:
        """Stick-centre path up to tick `i`, `(k, 2)` m (decimated to at most ~600 points)."""
        step = max(1, (i + 1) // 600)
        return self.stick_xy[: i + 1 : step]

    def entropy_window(self, i: int, seconds: float = 20.0) -> tuple[np.ndarray, np.ndarray]:
        """(t s, H bits) of the decisions in the `seconds` before tick `i`."""
        if self.entropy is None:
            return np.zeros(0), np.zeros(0)
        t = self.rec.agent_t
        hi = self.decision_index(i) + 1
        lo = int(np.searchsorted(t, self.t[i] - seconds, side="left"))
        return t[lo:hi], self.entropy[lo:hi]
