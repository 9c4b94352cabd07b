"""Calibrating the simulated population on the paper's study: its targets, the loss, the search
space, and the figures of a set of trials (the sweep's `trials.csv` rows).

The targets are the paper's Table 1 for the two conditions the fit may see (Yang &
Mavrogiannis, HRI 2025; method.md §6): success 98.6 % / 88.9 %, completion time 28.54 / 28.86 s
and the person's acceleration 0.67 / 0.69 m/s² for IC-MPC / Vanilla-MPC, the time and the
acceleration over successful trials only, as the paper's. VRNN's 51.4 % / 24.98 s / 0.71 m/s²
are never a target: they are the out-of-sample check of the fitted people.

The loss of a candidate population, written down:

    L = sum over c in (IC-MPC, Vanilla-MPC) of
        ((S_c - S*_c) / tol_S,c)² + ((T_c - T*_c) / tol_T)² + ((A_c - A*_c) / tol_A)²

with S the success rate (percentage points), T the mean completion time (s) and A the mean
acceleration (m/s²) of the candidate's simulated studies pooled over its seeds, starred the
paper's, and the scales the acceptance tolerances: tol_S = 5 points for IC-MPC and 7 for
Vanilla-MPC, tol_T = 2.5 s, tol_A = 0.12 m/s². Each term is 1 at the edge of the tolerance, so a
population that meets all six has L <= 6 and no one figure can hide behind the others. A
figure that cannot be computed (no trial, or no successful one) counts as missed by 3 scales.

The search space (`PARAMETERS`) is a handful of the population's traits that the gap calls for:
the helmet's step time and how much of the hands' motion it keeps between steps (the
acceleration, and what the robot's inference sees), how far ahead people look and how long
they wait before taking a stubborn robot's side (Vanilla-MPC's successes), and the lean to
their nearer side. Ranges keep their width and move their centre.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

__all__ = [
    "PARAMETERS",
    "TARGETS",
    "Parameter",
    "Target",
    "condition_figures",
    "loss",
    "rows_from_csv",
]


@dataclass(frozen=True)
class Target:
    """One condition's figures in the paper (Table 1; N = 24, 72 trials per condition).

    Attributes:
        robot: the robot spec. label: the paper's name. success: %. time, time_sd: s (mean
        and sd over successful trials). accel, accel_sd: m/s². fitted: whether the fit sees it.
        tol_success: points; the acceptance tolerance and the loss's scale.
    """

    robot: str
    label: str
    success: float
    time: float
    time_sd: float
    accel: float
    accel_sd: float
    fitted: bool
    tol_success: float = 5.0


TARGETS = (
    Target("icmpc", "IC-MPC", 98.6, 28.54, 1.26, 0.67, 0.15, True, 5.0),
    Target("vanilla", "Vanilla-MPC", 88.9, 28.86, 3.68, 0.69, 0.17, True, 7.0),
    Target("vrnn", "VRNN", 51.4, 24.98, 1.67, 0.71, 0.14, False, 0.0),
)
TOL_TIME = 2.5  # s
TOL_ACCEL = 0.12  # m/s²
PAPER_TRIALS = 72  # per condition
# the paper's tests of successful trials (Friedman over the three conditions, post-hoc paired
# Wilcoxon with Holm): completion time chi2(2) = 20.61, p < 0.001; IC-MPC vs Vanilla-MPC W = 92,
# p = 0.17; IC-MPC vs VRNN W = 3, p < 0.001 (IC-MPC slower); acceleration chi2(2) = 3.73,
# p = 0.15. Success had no test; IC-MPC's was "substantially higher".
PAPER_TESTS = {
    "completion_time_s": {"IC-MPC − Vanilla-MPC": 0.17, "IC-MPC − VRNN": 0.001, "friedman": 0.001},
    "accel_mps2": {"friedman": 0.15},
}


@dataclass(frozen=True)
class Parameter:
    """One axis of the search: a `population.*` key and its candidate values.

    Attributes:
        name: a short name. key: the setting (`population.step_time`). width: for a range, its
        width (the value searched is the centre; 0: a plain value). values: the candidates.
        step: how far the second pass looks either side of the best, in the value's unit.
    """

    name: str
    key: str
    width: float
    values: tuple[float, ...]
    step: float

    def setting(self, value: float) -> Any:
        """The setting's value for `value`: a range [c - w/2, c + w/2] (its low end at least
        `MIN_LOW`) or the number."""
        if self.width <= 0.0:
            return round(value, 4)
        half = 0.5 * self.width
        return [round(max(MIN_LOW, value - half), 4), round(max(MIN_LOW, value) + half, 4)]


MIN_LOW = 0.1  # the least the low end of a searched range may be (s or m)
PARAMETERS = (
    Parameter("step_time", "population.step_time", 0.3, (0.75, 0.9, 1.05), 0.075),
    Parameter("follow", "population.follow", 0.4, (0.3, 0.45, 0.6), 0.075),
    Parameter("look_ahead", "population.look_ahead", 1.0, (1.0, 1.5, 2.0), 0.25),
    Parameter("give_way", "population.give_way", 2.0, (1.5, 2.5, 3.5), 0.5),
    Parameter("lean", "population.lean", 0.0, (1.5, 3.0, 4.5), 0.75),
)


def _number(text: Any) -> float:
    try:
        v = float(text)
    except (TypeError, ValueError):
        return math.nan
    return v if math.isfinite(v) else math.nan


def rows_from_csv(rows: Iterable[Mapping[str, str]]) -> list[dict[str, Any]]:
    """A sweep's trials.csv rows as trial rows the report's tests read: robot, participant,
    study seed, cell, success, completion time, acceleration, side, start and outcome."""
    out = []
    for r in rows:
        out.append(
            {
                "cell": r.get("cell", ""),
                "study_seed": int(r.get("study_seed") or 0),
                "robot": r["robot"],
                "participant": int(r["participant"]),
                "start": r.get("start", ""),
                "outcome": r.get("outcome", ""),
                "cause": r.get("cause", ""),
                "success": r.get("success") == "true",
                "completion_time_s": _number(r.get("completion_time_s")),
                "accel_mps2": _number(r.get("accel_mps2")),
                "side": r.get("side") or None,
                "kind": r.get("person_kind") or None,
            }
        )
    return out


def condition_figures(rows: Sequence[Mapping[str, Any]], robot: str) -> dict[str, float]:
    """Success (%), mean completion time (s) and acceleration (m/s²) of `robot`'s trials (the
    time and acceleration over successful trials); `n` trials, `n_ok` successful."""
    mine = [r for r in rows if r["robot"] == robot]
    ok = [r for r in mine if r["success"]]
    times = [r["completion_time_s"] for r in ok if math.isfinite(r["completion_time_s"])]
    accels = [r["accel_mps2"] for r in ok if math.isfinite(r["accel_mps2"])]
    return {
        "n": len(mine),
        "n_ok": len(ok),
        "success": 100.0 * len(ok) / len(mine) if mine else math.nan,
        "time": sum(times) / len(times) if times else math.nan,
        "accel": sum(accels) / len(accels) if accels else math.nan,
    }


def loss_terms(rows: Sequence[Mapping[str, Any]]) -> dict[str, float]:
    """Each of the six terms of the loss (see the module docstring), by `robot.figure`."""
    out: dict[str, float] = {}
    for t in TARGETS:
        if not t.fitted:
            continue
        f = condition_figures(rows, t.robot)
        for name, target, tol in (
            ("success", t.success, t.tol_success),
            ("time", t.time, TOL_TIME),
            ("accel", t.accel, TOL_ACCEL),
        ):
            err = (f[name] - target) / tol
            out[f"{t.robot}.{name}"] = err * err if math.isfinite(err) else 9.0
    return out


def loss(rows: Sequence[Mapping[str, Any]]) -> float:
    """The loss of a candidate's trials (module docstring): the sum of `loss_terms`."""
    return float(sum(loss_terms(rows).values()))
