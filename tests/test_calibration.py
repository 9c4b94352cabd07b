"""The calibration's loss, search space and report (bench/calibrate.py's pieces), on made rows."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest

from sandbox.simstudy.calibration import (
    MIN_LOW,
    PARAMETERS,
    TARGETS,
    TOL_ACCEL,
    TOL_TIME,
    condition_figures,
    loss,
    loss_terms,
    rows_from_csv,
)
from sandbox.simstudy.calibration_report import write_report


def made_rows(
    robot: str, success: float, time: float, accel: float, seed: int = 10, n: int = 60
) -> list[dict[str, Any]]:
    """`n` trials of `robot`, `success` % of them successful at `time` s and `accel` m/s²."""
    ok = round(n * success / 100.0)
    rows = []
    for k in range(n):
        good = k < ok
        rows.append(
            {
                "cell": "c00",
                "study_seed": seed,
                "robot": robot,
                "participant": k % 20,
                "start": ("side", "behind", "front")[k % 3],
                "outcome": "goal" if good else "collision",
                "cause": "",
                "success": good,
                "completion_time_s": time + 0.01 * (k % 5) if good else math.nan,
                "accel_mps2": accel + 0.001 * (k % 7) if good else math.nan,
                "side": "left" if k % 2 else "right",
                "kind": "responsive",
            }
        )
    return rows


def on_target(**errors: float) -> list[dict[str, Any]]:
    """Rows on the paper's figures, but for `errors` (e.g. icmpc_time=2.5)."""
    rows = []
    for t in TARGETS[:2]:
        e = {k.partition("_")[2]: v for k, v in errors.items() if k.startswith(t.robot)}
        rows += made_rows(
            t.robot,
            t.success + e.get("success", 0.0),
            t.time + e.get("time", 0.0),
            t.accel + e.get("accel", 0.0),
            n=1000,
        )
    return rows


def test_the_loss_is_the_written_sum_of_six_scaled_squares() -> None:
    assert loss(on_target()) < 0.01
    terms = loss_terms(on_target(icmpc_time=TOL_TIME, vanilla_accel=-TOL_ACCEL))
    assert terms["icmpc.time"] == pytest.approx(1.0, abs=0.02)  # the tolerance's edge: 1
    assert terms["vanilla.accel"] == pytest.approx(1.0, abs=0.1)
    assert set(terms) == {
        f"{r}.{f}" for r in ("icmpc", "vanilla") for f in ("success", "time", "accel")
    }
    assert loss_terms(on_target(vanilla_success=-14.0))["vanilla.success"] == pytest.approx(
        4.0, abs=0.1
    )
    # VRNN is never a target, and a condition with no trial misses every figure by 3 scales
    only_ic = [r for r in on_target() if r["robot"] == "icmpc"]
    assert loss_terms(only_ic)["vanilla.time"] == 9.0
    assert not any(k.startswith("vrnn") for k in loss_terms(on_target()))


def test_figures_follow_table_1() -> None:
    rows = made_rows("icmpc", 75.0, 28.0, 0.7, n=40)
    f = condition_figures(rows, "icmpc")
    assert (f["n"], f["n_ok"], f["success"]) == (40, 30, 75.0)
    assert 28.0 <= f["time"] <= 28.05 and 0.7 <= f["accel"] <= 0.71  # successful trials only


def test_rows_from_a_sweep_csv() -> None:
    csv_row = {
        "cell": "c01_step_time-0.8,1.1",
        "study_seed": "100",
        "robot": "vanilla",
        "participant": "3",
        "start": "front",
        "outcome": "goal",
        "cause": "x",
        "success": "true",
        "completion_time_s": "27.5",
        "accel_mps2": "",
        "side": "left",
        "person_kind": "committed",
    }
    (row,) = rows_from_csv([csv_row])
    assert row["success"] is True and row["participant"] == 3 and row["study_seed"] == 100
    assert row["completion_time_s"] == 27.5 and math.isnan(row["accel_mps2"])


def test_a_searched_range_keeps_its_width_and_a_positive_low_end() -> None:
    step = next(p for p in PARAMETERS if p.name == "step_time")
    assert step.setting(0.9) == [0.75, 1.05]
    give = next(p for p in PARAMETERS if p.name == "give_way")
    low, high = give.setting(0.5)
    assert low == MIN_LOW and high == pytest.approx(0.5 + 0.5 * give.width)
    lean = next(p for p in PARAMETERS if p.name == "lean")
    assert lean.setting(3.0) == 3.0


def test_the_report_sets_paper_against_simulated_and_says_what_fails(tmp_path: Path) -> None:
    rows = []
    for seed in (10, 11, 12):
        rows += made_rows("icmpc", 97.0, 28.0 + 0.2 * seed - 2.0, 0.65, seed)
        rows += made_rows("vanilla", 70.0, 29.0, 0.70, seed)  # too few successes
        rows += made_rows("vrnn", 50.0, 25.5, 0.72, seed)
    best = {p.name: p.values[1] for p in PARAMETERS}
    budget = [{"pass": 1, "parameter": "step_time", "trials": 216, "wall_s": 200.0}]
    write_report(tmp_path, best, [], budget, rows, (10, 11, 12), 20)
    report = (tmp_path / "report.md").read_text(encoding="utf-8")
    assert (tmp_path / "calibration.png").stat().st_size > 1000
    table = (tmp_path / "table.md").read_text(encoding="utf-8")
    assert "98.6" in table and "88.9" in table and "51.4" in table  # the paper's figures
    assert "**96.7** ✓" in table and "**70.0** ✗" in table  # within / outside the tolerance
    assert "Fitted: the six figures of IC-MPC and Vanilla-MPC" in report
    assert "Vanilla-MPC: success rate (%) 70.0 against the paper's 88.9" in report
    assert "VRNN (predicted)" in report and "216 trials" in report
    assert "## The significance pattern" in report and "Completion time: Friedman" in report
