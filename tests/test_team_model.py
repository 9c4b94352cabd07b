"""The carry profile's team model (agents.icmpc.team) against the pymunk world.

Recorded trials (the released IC-MPC with committed people from every lab start, so the wrist
meets its stops, behind) give, every 0.5 s, the observation, the commands the robot was sent
and the velocity the person's legs were asked for. From each observation the model is rolled
out under those commands with the person's end moving at that velocity, and its stick is
compared with the world's 1 s and 3 s later: the error of the model alone, not that of the
planner's guess of where the person goes.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from agents.geometry import stick_pose_scalar
from agents.icmpc.team import HX, PX, PY, TH, UX, UY, YAW, TeamRollout, X, Y
from scenes.loader import load_scene

pytest.importorskip("pymunk")

LAB = load_scene("lab")
CONTROL_DT = 1.0 / 15.0  # s, the robot's control period: one command per model step
SLIP = 100.0 / (70.0 / 0.12)  # m/s, the world's grip over the person's damping (WorldConfig)
TRIALS = [(start, side) for start in ("side", "behind", "front") for side in ("left", "right")]


def record(start: str, side: str, seed: int = 0, seconds: float = 24.0) -> list[Any]:
    """The ticks of one lab trial of the reference IC-MPC with `committed:side`."""
    from sandbox.trial import TrialSpec, build_trial

    spec = TrialSpec(
        robot="icmpc", human=f"committed:{side}", start=start, out=None, max_time=seconds, seed=seed
    )
    run = build_trial(spec)
    run.reset()
    ticks = []
    while not run.done:
        ticks.append(run.step())
    return ticks


def prediction_errors(ticks: list[Any], horizons: tuple[float, ...] = (1.0, 3.0)) -> dict:
    """Errors of the model's stick, from every 0.5 s of the trial, at each horizon (s):
    {horizon: (centre error m, angle error rad, at a stop, centre error m of the stick held
    rigid with the predicted base at the wrist yaw of the start, the reference's model)}."""
    model = TeamRollout(
        CONTROL_DT, LAB.wrist_xy, LAB.stick_length, LAB.wrist_yaw_limits, slip_speed=SLIP
    )
    per = round(CONTROL_DT * 60)  # ticks per model step (the world ticks at 60 Hz)
    steps = round(max(horizons) / CONTROL_DT)
    out: dict[float, tuple[list[float], list[float], list[bool], list[float]]] = {
        h: ([], [], [], []) for h in horizons
    }
    for i0 in range(0, len(ticks) - steps * per, 30):
        if ticks[i0 + steps * per].outcome is not None:
            break
        if not ticks[i0].decided:
            continue
        obs, run = ticks[i0].obs, ticks[i0 : i0 + steps * per]
        cmds = np.array([[k.human_cmd.vx, k.human_cmd.vy] for k in run])
        v_h = cmds.reshape(steps, per, 2).mean(axis=1)  # what the person asked their legs for
        V = np.array([[k.robot_cmd.v, k.robot_cmd.omega] for k in run[::per]])[None]
        s0 = model.start(obs.tf_map_robot, obs.v_robot, obs.wrist_yaw, v_h)
        pred = model(s0, V)[0]
        np.testing.assert_allclose(pred[:, HX], pred[:, PX] + 0.5 * LAB.stick_length * pred[:, UX])
        for h in horizons:
            s, true = pred[round(h / CONTROL_DT) - 1], ticks[i0 + round(h / CONTROL_DT) * per]
            x, y, phi = true.truth["stick"]
            dphi = (math.atan2(s[UX], -s[UY]) - phi + math.pi) % (2 * math.pi) - math.pi
            rigid = stick_pose_scalar(
                (s[X], s[Y], s[TH]), LAB.wrist_xy, obs.wrist_yaw, LAB.stick_length
            )
            lo, hi = LAB.wrist_yaw_limits
            out[h][0].append(math.hypot(s[PX] - x, s[PY] - y))
            out[h][1].append(abs(dphi))
            out[h][2].append(min(abs(s[YAW] - lo), abs(s[YAW] - hi)) < 1e-9)
            out[h][3].append(math.hypot(rigid[0] - x, rigid[1] - y))
    return out


@pytest.fixture(scope="module")
def errors() -> dict[float, list[np.ndarray]]:
    """Errors pooled over the six lab trials: {horizon: [centre, angle, at a stop, rigid]}."""
    pooled: dict[float, list[list[Any]]] = {}
    for start, side in TRIALS:
        for h, parts in prediction_errors(record(start, side)).items():
            for mine, theirs in zip(pooled.setdefault(h, [[], [], [], []]), parts, strict=True):
                mine += theirs
    return {h: [np.array(x) for x in parts] for h, parts in pooled.items()}


def test_the_model_predicts_the_stick_over_one_and_three_seconds(
    errors: dict[float, list[np.ndarray]],
) -> None:
    # The bounds: the model is quasi-static, the world is not. The person's legs close a
    # velocity error in 0.12 s (a change of 0.5 m/s is 6 cm behind the model's), the wheels'
    # ramp is integrated over whole control periods and a drag starts sharply at the grip in
    # the model, smoothly in the world; over 1 s that is a few cm at worst, over 3 s about a
    # decimetre. The stick held rigid with the base (the reference profile's model, given the
    # same base) is off by decimetres: the free wrist is most of what there is to predict.
    e1, a1, _, rigid1 = errors[1.0]
    e3, a3, _, rigid3 = errors[3.0]
    assert len(e1) >= 100
    assert np.median(e1) < 0.02 and np.percentile(e1, 95) < 0.06, np.percentile(e1, [50, 95])
    assert np.median(e3) < 0.05 and np.percentile(e3, 95) < 0.15, np.percentile(e3, [50, 95])
    assert np.median(a3) < 0.05, np.median(a3)
    assert np.percentile(rigid3, 95) > 3.0 * np.percentile(e3, 95), np.percentile(rigid3, 95)


def test_the_stops_are_met_and_held(errors: dict[float, list[np.ndarray]]) -> None:
    # from behind the stick sits at the upper stop for long stretches: the model holds it there
    # and turns the base with the person's pull, as the world does
    _, a3, stop3, _ = errors[3.0]
    assert stop3.sum() >= 5
    assert np.median(a3[stop3]) < 0.1, np.median(a3[stop3])
