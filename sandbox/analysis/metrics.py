"""The study's metrics from one recording (simulated trials and real pilots alike).

`trial_metrics(rec)` returns a flat, JSON-ready dict:

* `outcome`, `cause`, `success` (outcome `goal`), `end_time_s`, `completion_time_s` (the end
  of a successful trial: in simulation the robot's stop after the stick reached the goal
  region, as the study timed its trials; None unless successful), `goal_region_s` (when the
  stick first reached the goal region, from the `goal_region` event; None if it did not or
  the recording has no such event).
* `accel_mps2`: the person's mean acceleration as the released analysis computes it
  (`signals.mean_acceleration`: drop the first 1 s and the last 4 s, resample to 10 Hz at three
  phase offsets, keep the series with the smallest peak speed, difference twice, average the
  norms). The released analysis read helmet positions at 120 Hz; here the person's tracked
  positions (the simulated helmet, `agents.humans.gait`) at the tick rate (60 Hz in
  simulation) are used, with the offsets spread over the
  0.1 s period in the same way (0, 2 and 4 ticks at 60 Hz; 0, 4 and 8 samples at 120 Hz).
* `path_stick_m`, `path_human_m`, `path_robot_m`: path lengths.
* `winding`, `side`: per obstacle, the winding number of the stick-centre path, anchored so a
  start behind the obstacle on the obstacle-goal axis is 0 (`winding.initial_winding`), and the
  passing side "left" (w < 0) / "right" (w > 0) once |w| >= 1/4, else None. `side` (one string)
  joins them, e.g. "left" or "left,right"; None if any obstacle is not passed.
* `clearance_stick_m`, `clearance_robot_m`, `clearance_human_m`: minimum distance over the trial
  to any obstacle surface: the stick as a segment, the robot's footprint rectangle, the person's
  body circle (the simulator's true body when recorded, not the helmet).
* `force_mean_n`, `force_p95_n`, `force_max_n` per recorded grasp force (ground truth).
* `entropy_source` ("agent" when the controller reported its belief, "observer" when it was
  recomputed from the recording with the released inference, None otherwise);
  `entropy_mean_bits`, `t_low_entropy_s` (the first time from which the entropy stays below
  0.1 bit until the end of the trial; None if it never does). `entropy_mean_observer_bits`,
  `t_low_entropy_observer_s`: the same by the released inference recomputed from the recording
  for every controller, so that conditions whose controllers believe by different models
  compare on one yardstick (None for scenes with other than one obstacle).
* `zigzags`: lateral reversals of the stick centre (across the obstacle-goal axis of the first
  obstacle on the way) before that obstacle is passed, with a 5 cm hysteresis.
* `plan_ms_median`, `plan_ms_p99`, `deadline_misses` (plans slower than 1000 / control_hz ms),
  `plans`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from agents.geometry import stick_ends
from agents.icmpc import winding
from agents.recording import Recording
from sandbox.analysis import recorded, signals
from sandbox.analysis.rows import Series
from scenes.model import Scene
from scenes.recorded import scene_from_record

ZIGZAG_HYSTERESIS = 0.05  # m
LOW_ENTROPY_BITS = 0.1  # bit
SERIES_HZ = 10.0  # Hz, stick paths kept for the density figure


def _num(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


def passing(stick_xy: np.ndarray, scene: Scene) -> tuple[list[float], list[str | None]]:
    """Anchored winding numbers of the stick path around each obstacle and the passing sides."""
    obstacles = scene.obstacle_centres()
    if len(stick_xy) == 0 or len(obstacles) == 0:
        return [], []
    w0 = winding.initial_winding(stick_xy[0], obstacles, scene.goal)[0]
    w = w0 + winding.winding_numbers(stick_xy, obstacles)[0]
    sides = [None if abs(x) < winding.PASSED_AT else ("left" if x < 0 else "right") for x in w]
    return [float(x) for x in w], sides


def zigzags(stick_xy: np.ndarray, scene: Scene, hysteresis: float = ZIGZAG_HYSTERESIS) -> int:
    """Lateral reversals of the stick before the first obstacle on its way is passed."""
    obstacles = scene.obstacle_centres()
    if len(stick_xy) < 2 or len(obstacles) == 0:
        return 0
    first = int(np.argmin(np.hypot(*(obstacles - stick_xy[0]).T)))
    o = obstacles[first]
    w0 = winding.initial_winding(stick_xy[0], o, scene.goal)[0, 0]
    w = w0 + winding.cumulative_winding(stick_xy, o)[:, 0]
    past = np.flatnonzero(np.abs(w) >= winding.PASSED_AT)
    end = int(past[0]) if past.size else len(stick_xy)
    _, left = signals.lateral_axis(o, scene.goal)
    return signals.zigzag_count((stick_xy[:end] - o) @ left, hysteresis)


def clearances(rec: Recording, scene: Scene, stick: np.ndarray) -> dict[str, float | None]:
    """Minimum distances (m) of the stick, the robot footprint and the person to obstacles."""
    if not scene.obstacles or len(stick) == 0:
        return {"clearance_stick_m": None, "clearance_robot_m": None, "clearance_human_m": None}
    wrist_end, hand_end = stick_ends(stick, scene.stick_length)
    size, radius = scene.base_size, scene.person_radius
    a, b = signals.rectangle_edges(recorded.robot_poses(rec), size[0], size[1], (0.0, 0.0))
    person = recorded.body_xy(rec)
    d_stick = d_robot = d_human = math.inf
    for o in scene.obstacles:
        d_stick = min(d_stick, float(signals.segment_clearance(wrist_end, hand_end, o).min()))
        d_robot = min(
            d_robot, float(signals.segment_clearance(a.reshape(-1, 2), b.reshape(-1, 2), o).min())
        )
        d_human = min(d_human, float(np.maximum(o.distance(person) - radius, 0.0).min()))
    return {
        "clearance_stick_m": d_stick,
        "clearance_robot_m": d_robot,
        "clearance_human_m": d_human,
    }


def entropy(
    rec: Recording, scene: Scene, stick: np.ndarray
) -> tuple[str | None, np.ndarray, np.ndarray]:
    """(source, t (m,), H (m,)) of the strategy entropy in bits over the trial.

    The controller's own `entropy_bits` when it reported one; otherwise, for single-obstacle
    scenes, the released inference (`reference.posterior`) applied to the recording at the
    planning rate: object = stick centre, human action = the tracked velocity, robot action =
    the odometry speed along the base heading.
    """
    got = recorded.agent_series(rec, "entropy_bits")
    if got is not None:
        t, h = got
        return "agent", t, h.reshape(len(t), -1)[:, 0]
    t, h = observer_entropy(rec, scene, stick)
    return ("observer" if len(t) else None), t, h


def observer_entropy(
    rec: Recording, scene: Scene, stick: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(t (m,), H (m,)) in bits: the released inference (`reference.posterior`) applied to the
    recording at the planning rate, whatever the controller believed (one yardstick for every
    condition); empty for scenes with other than one obstacle. Object = stick centre, human
    action = the tracked velocity, robot action = the odometry speed along the base heading."""
    if len(scene.obstacles) != 1 or len(rec.t) == 0:
        return np.zeros(0), np.zeros(0)
    from agents.icmpc import reference

    idx = np.flatnonzero(rec.decided) if rec.decided.any() else np.arange(len(rec.t))
    th = rec.column("robot_th")[idx]
    v = rec.column("robot_v")[idx]
    v_robot = np.stack([v * np.cos(th), v * np.sin(th)], 1)
    v_human = np.stack([rec.column("human_vx")[idx], rec.column("human_vy")[idx]], 1)
    post = reference.posterior(
        stick[idx, :2], v_human, v_robot, scene.obstacles[0].centre, scene.goal
    )
    return rec.t[idx], reference.entropy_bits(post)


def plan_stats(rec: Recording) -> dict[str, Any]:
    """Planning time median and p99 (ms) and deadline misses from the decision info."""
    got = recorded.agent_series(rec, "plan_ms")
    control_hz = float((rec.meta.get("loop") or {}).get("control_hz", 15.0))
    if got is None:
        return {"plan_ms_median": None, "plan_ms_p99": None, "deadline_misses": None, "plans": 0}
    ms = got[1].reshape(-1)
    ms = ms[np.isfinite(ms)]
    return {
        "plan_ms_median": float(np.median(ms)),
        "plan_ms_p99": float(np.percentile(ms, 99)),
        "deadline_misses": int(np.sum(ms > 1000.0 / control_hz)),
        "plans": int(ms.size),
    }


def force_stats(rec: Recording) -> dict[str, float | None]:
    """Mean, 95th percentile and maximum (N) of each recorded interaction force."""
    out: dict[str, float | None] = {}
    for name, mag in sorted(recorded.force_norms(rec).items()):
        mag = mag[np.isfinite(mag)]
        base = name.removesuffix("_n")
        if mag.size == 0:
            out.update({f"{base}_mean_n": None, f"{base}_p95_n": None, f"{base}_max_n": None})
            continue
        out[f"{base}_mean_n"] = float(mag.mean())
        out[f"{base}_p95_n"] = float(np.percentile(mag, 95))
        out[f"{base}_max_n"] = float(mag.max())
    return out


def trial_metrics(rec: Recording, scene: Scene | None = None) -> dict[str, Any]:
    """Every metric of one trial (see the module docstring), JSON-ready."""
    scene = scene or scene_from_record(rec.meta, str(rec.path / "meta.json"))
    o = rec.outcome or (rec.meta.get("outcome") and _outcome_from_meta(rec.meta["outcome"]))
    stick = recorded.stick_poses(rec, scene)
    person = recorded.human_xy(rec)
    w, sides = passing(stick[:, :2], scene)
    source, t_h, h = entropy(rec, scene, stick)
    success = bool(o is not None and o.kind == "goal")
    out: dict[str, Any] = {
        "outcome": o.kind if o is not None else "incomplete",
        "cause": o.cause if o is not None else "the recording has no outcome",
        "success": success,
        "end_time_s": float(o.t) if o is not None else (float(rec.t[-1]) if len(rec.t) else 0.0),
        "completion_time_s": float(o.t) if success and o is not None else None,
        "goal_region_s": next((float(e.t) for e in rec.events if e.kind == "goal_region"), None),
        "accel_mps2": _num(signals.mean_acceleration(rec.t, person)),
        "path_stick_m": signals.path_length(stick[:, :2]),
        "path_human_m": signals.path_length(person),
        "path_robot_m": signals.path_length(recorded.robot_poses(rec)[:, :2]),
        "winding": w,
        "sides": sides,
        "side": None if not sides or None in sides else ",".join(s or "" for s in sides),
        **clearances(rec, scene, stick),
        **force_stats(rec),
        "entropy_source": source,
        "entropy_mean_bits": float(np.mean(h)) if h.size else None,
        "t_low_entropy_s": signals.time_to_stay_below(t_h, h, LOW_ENTROPY_BITS),
        **_observer_metrics(rec, scene, stick, source, t_h, h),
        "zigzags": zigzags(stick[:, :2], scene),
        **plan_stats(rec),
    }
    return out


def _observer_metrics(
    rec: Recording,
    scene: Scene,
    stick: np.ndarray,
    source: str | None,
    t: np.ndarray,
    h: np.ndarray,
) -> dict[str, float | None]:
    """`entropy_mean_observer_bits`, `t_low_entropy_observer_s`: the entropy metrics by the
    released inference for every controller (the same numbers as the others when the entropy
    already is the observer's)."""
    if source != "observer":
        t, h = observer_entropy(rec, scene, stick)
    return {
        "entropy_mean_observer_bits": float(np.mean(h)) if h.size else None,
        "t_low_entropy_observer_s": signals.time_to_stay_below(t, h, LOW_ENTROPY_BITS),
    }


def _outcome_from_meta(d: dict[str, Any]):  # type: ignore[no-untyped-def]
    from agents.types import Outcome

    return Outcome(d["kind"], d.get("cause", ""), float(d["t"]))


def trial_series(rec: Recording, scene: Scene | None = None) -> Series:
    """Compact series for the study figures: the stick path at 10 Hz `(n, 2)` and the
    entropy in 0.1 s bins over the first 20 s (`plots.bin_series`)."""
    from sandbox.analysis.plots import bin_series

    scene = scene or scene_from_record(rec.meta, str(rec.path / "meta.json"))
    stick = recorded.stick_poses(rec, scene)
    step = max(1, int(round(1.0 / (SERIES_HZ * _dt(rec.t)))))
    _, t_h, h = entropy(rec, scene, stick)
    return {
        "stick_xy": np.round(stick[::step, :2], 4).tolist(),
        "entropy_binned": [
            None if not math.isfinite(x) else round(float(x), 6) for x in bin_series(t_h, h)
        ],
    }


def _dt(t: np.ndarray) -> float:
    return float(np.median(np.diff(t))) if len(t) > 1 else 1.0 / 60.0
