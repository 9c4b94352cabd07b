"""Metrics on hand-made arrays with known answers, and on a hand-made recording."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sandbox.analysis import signals
from sandbox.analysis.metrics import passing, zigzags
from scenes.loader import load_scene
from scenes.model import Obstacle


def test_acceleration_of_a_circle_is_r_omega_squared() -> None:
    t = np.arange(0.0, 30.0, 1.0 / 60.0)
    r, w = 0.5, 0.8
    xy = np.stack([r * np.cos(w * t), r * np.sin(w * t)], axis=1)
    # 10 Hz central differences of a circle shrink |a| by (sin(w dt/2)/(w dt/2))^2
    dt = 0.1
    expected = r * w * w * (math.sin(w * dt / 2) / (w * dt / 2)) ** 2
    assert signals.mean_acceleration(t, xy) == pytest.approx(expected, rel=1e-6)


def test_acceleration_of_constant_acceleration_and_of_constant_velocity() -> None:
    t = np.arange(0.0, 20.0, 1.0 / 120.0)
    xy = np.stack([0.5 * 0.3 * t**2, 0.2 * t], axis=1)
    assert signals.mean_acceleration(t, xy) == pytest.approx(0.3, rel=1e-9)
    straight = np.stack([0.4 * t, -0.1 * t], axis=1)
    assert signals.mean_acceleration(t, straight) == pytest.approx(0.0, abs=1e-9)


def test_acceleration_drops_the_first_second_and_the_last_four() -> None:
    t = np.arange(0.0, 12.0, 1.0 / 60.0)
    x = np.where(t < 1.0, np.sin(40 * t), 0.0) + np.where(t > 8.0, np.sin(40 * t), 0.0)
    xy = np.stack([x, np.zeros_like(t)], axis=1)
    assert signals.mean_acceleration(t, xy) == pytest.approx(0.0, abs=1e-9)
    assert math.isnan(signals.mean_acceleration(t[:200], xy[:200]))


def test_acceleration_keeps_the_phase_with_the_smallest_peak_speed() -> None:
    # A one-sample spike every 0.1 s at offset 0 is seen only by the phase-0 series.
    t = np.arange(0.0, 20.0, 1.0 / 60.0)
    x = np.zeros_like(t)
    x[::6] = 0.05
    xy = np.stack([x, np.zeros_like(t)], axis=1)
    series = signals.resample_phases(t, xy)
    assert len(series) == 3 and np.allclose(series[0][:, 0], 0.05)
    assert np.allclose(series[1][:, 0], 0.0) and np.allclose(series[2][:, 0], 0.0)
    assert signals.mean_acceleration(t, xy) == pytest.approx(0.0, abs=1e-9)


def test_zigzag_counts_reversals_with_hysteresis() -> None:
    rng = np.random.default_rng(0)
    drift = np.linspace(0.0, 0.4, 100)
    assert signals.zigzag_count(drift) == 0
    s_shape = np.concatenate(
        [np.linspace(0, 0.3, 50), np.linspace(0.3, -0.3, 100), np.linspace(-0.3, 0.1, 60)]
    )
    assert signals.zigzag_count(s_shape) == 2
    assert signals.zigzag_count(s_shape + rng.normal(0.0, 0.002, s_shape.size)) == 2
    assert signals.zigzag_count(rng.normal(0.0, 0.002, 1000)) == 0
    small = 0.02 * np.sin(np.linspace(0, 12 * np.pi, 600))
    assert signals.zigzag_count(small, hysteresis=0.05) == 0
    assert signals.zigzag_count(small, hysteresis=0.01) == 12  # 6 maxima, 6 minima


def test_time_to_stay_below() -> None:
    t = np.arange(6) * 0.5
    assert signals.time_to_stay_below(t, [1, 0.05, 0.5, 0.01, 0.0, 0.0]) == 1.5
    assert signals.time_to_stay_below(t, [0.0] * 6) == 0.0
    assert signals.time_to_stay_below(t, [0.0, 0, 0, 0, 0, 0.2]) is None
    assert signals.time_to_stay_below(t, [0.0, 0, np.nan, 0, 0, 0]) == 1.5
    assert signals.time_to_stay_below([], []) is None


def test_passing_side_and_zigzags_in_the_lab() -> None:
    lab = load_scene("lab")
    y = np.linspace(1.6, -2.3, 400)
    bump = 0.45 * np.exp(-(y**2) / 0.3)  # passes the obstacle at (0.5, 0) on one side
    left = np.stack([0.5 + bump, y], axis=1)  # +x is LEFT for a team walking -y
    right = np.stack([0.5 - bump, y], axis=1)
    w_left, sides_left = passing(left, lab)
    w_right, sides_right = passing(right, lab)
    assert sides_left == ["left"] and w_left[0] < -0.25
    assert sides_right == ["right"] and w_right[0] > 0.25
    _, undecided = passing(left[:100], lab)  # still behind the obstacle
    assert undecided == [None]
    assert zigzags(left, lab) == 0
    wobble = left.copy()
    wobble[:150, 0] += 0.15 * np.sin(np.linspace(0, 3 * np.pi, 150))
    assert zigzags(wobble, lab) >= 2


def test_segment_clearance_is_exact() -> None:
    box = Obstacle("box", (0.0, 0.0), size=(0.2, 0.2))
    a = np.array([[-1.0, 0.5], [-1.0, 0.0], [0.5, 0.5]])
    b = np.array([[1.0, 0.5], [1.0, 0.0], [0.6, 0.6]])
    d = signals.segment_clearance(a, b, box)
    assert d[0] == pytest.approx(0.4)  # parallel above the box
    assert d[1] == 0.0  # crosses it
    assert d[2] == pytest.approx(math.hypot(0.4, 0.4))  # corner (0.1, 0.1) to (0.5, 0.5)
    circle = Obstacle("circle", (0.0, 0.0), radius=0.1)
    assert signals.segment_clearance([[-1, 0.3]], [[1, 0.3]], circle)[0] == pytest.approx(0.2)


def test_path_length() -> None:
    assert signals.path_length([[0, 0], [3, 4], [3, 5]]) == pytest.approx(6.0)
    assert signals.path_length([[0, 0]]) == 0.0


def test_metrics_of_a_recorded_trial(recordings_dir) -> None:  # type: ignore[no-untyped-def]
    from agents.recording import load_recording
    from agents.spec import TrialSpec
    from sandbox.analysis.metrics import trial_metrics, trial_series
    from sandbox.trial import build_trial

    spec = TrialSpec(
        robot="straight", human="committed:left", start="side", out=str(recordings_dir)
    )
    result = build_trial(spec).run()
    rec = load_recording(result.recording)
    m = trial_metrics(rec)
    assert m["outcome"] == result.outcome.kind
    assert m["success"] == result.outcome.success
    if m["success"]:
        assert m["completion_time_s"] == pytest.approx(result.outcome.t)
        assert m["side"] == "left" and m["sides"] == ["left"]
    assert m["entropy_source"] == "observer"  # the straight robot reports no belief
    assert 0.0 <= m["entropy_mean_bits"] <= 1.0
    assert m["entropy_mean_observer_bits"] == m["entropy_mean_bits"]  # the same yardstick
    assert m["t_low_entropy_observer_s"] == m["t_low_entropy_s"]
    assert math.isfinite(m["accel_mps2"]) and m["accel_mps2"] >= 0.0
    assert m["path_stick_m"] > 1.0 and m["clearance_stick_m"] >= 0.0
    assert m["force_hand_max_n"] >= m["force_hand_p95_n"] >= 0.0
    assert m["plan_ms_median"] is None and m["plans"] == 0
    s = trial_series(rec)
    assert len(s["entropy_binned"]) == 200 and len(s["stick_xy"]) > 10


def test_a_controller_with_its_own_belief_is_also_measured_by_the_released_inference(
    recordings_dir,
) -> None:  # type: ignore[no-untyped-def]
    # the paper profile believes by the paper's model: its own entropy is reported as the
    # agent's, and the released inference's, recomputed from the recording, beside it
    from agents.recording import load_recording
    from agents.spec import TrialSpec
    from sandbox.analysis import recorded
    from sandbox.analysis.metrics import observer_entropy, trial_metrics
    from sandbox.trial import build_trial
    from scenes.loader import load_scene

    spec = TrialSpec(
        robot="icmpc:paper",
        human="committed:left",
        start="side",
        out=str(recordings_dir),
        max_time=12.0,
    )
    rec = load_recording(build_trial(spec).run().recording)
    m = trial_metrics(rec)
    assert m["entropy_source"] == "agent"
    lab = load_scene("lab")
    t, h = observer_entropy(rec, lab, recorded.stick_poses(rec, lab))
    assert len(t) == int(rec.decided.sum()) and ((h >= 0.0) & (h <= 1.0)).all()
    assert m["entropy_mean_observer_bits"] == pytest.approx(float(np.mean(h)))
    assert m["entropy_mean_observer_bits"] != pytest.approx(m["entropy_mean_bits"], abs=1e-3)
