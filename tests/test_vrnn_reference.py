"""The VRNN baseline in numpy against the authors' release: the checkpoint reader, every
stage of the pipeline on the worked examples (tolerances of the data README), and the quirks
of vrnn.md §8. The data sits in ../shared/data/vrnn/; tests skip when it is absent."""

from __future__ import annotations

import json
import os
import pickle
import zipfile
from pathlib import Path

import numpy as np
import pytest

from agents.icmpc.dynamics import UnicycleRollout
from agents.vrnn import reference as R
from agents.vrnn.checkpoint import CheckpointError, read_checkpoint
from agents.vrnn.network import Network
from agents.vrnn.sim import tracking_targets
from tests.vrnn_data import examples, need

F64 = dict(samples=1e-6, waypoints=1e-6, rewards=1e-5, path=1e-9)  # vs the *_f64 keys
F32 = dict(samples=0.5, waypoints=0.5, rewards=1e-2, path=1e-3, costs=1e-4)  # vs float32 keys


@pytest.fixture(scope="module")
def weights() -> dict[str, np.ndarray]:
    return R.load_checkpoint(need("model.ckpt"))


@pytest.fixture(scope="module")
def pipe() -> dict[str, np.ndarray]:
    return examples("pipeline")


# --- the checkpoint reader ------------------------------------------------------------------
def test_the_reader_gives_the_tensors_of_the_reference_npz(weights) -> None:  # type: ignore[no-untyped-def]
    with np.load(need("vrnn_weights.npz")) as ref:
        keys = [k for k in ref.files if not k.endswith("_json")]
        assert sorted(weights) == sorted(keys)
        for k in keys:
            assert weights[k].dtype == np.float32 and np.array_equal(weights[k], ref[k]), k
        hparams = json.loads(str(ref["hparams_json"]))
    ckpt = read_checkpoint(need("model.ckpt"))
    assert ckpt["epoch"] == 50 and ckpt["global_step"] == 8415
    stored = {k: v for k, v in hparams.items() if not k.startswith("_")}
    assert ckpt["hyper_parameters"]["hparams"] == stored  # the argparse.Namespace, as a dict


def _zip(tmp_path: Path, payload: bytes, name: str = "evil.ckpt") -> Path:
    path = tmp_path / name
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("archive/data.pkl", payload)
        z.writestr("archive/version", "3\n")
    return path


class _Shell:
    def __init__(self, command: str) -> None:
        self.command = command

    def __reduce__(self):  # type: ignore[no-untyped-def]
        return (os.system, (self.command,))


def test_a_checkpoint_naming_another_global_is_refused_unexecuted(tmp_path: Path) -> None:
    marker = tmp_path / "ran"
    payload = pickle.dumps({"state_dict": _Shell(f"touch {marker}")}, protocol=2)
    with pytest.raises(CheckpointError) as err:
        R.load_checkpoint(_zip(tmp_path, payload))
    text = str(err.value)
    assert "refused" in text and "system" in text and "nothing in it was run" in text
    assert "\n" not in text and not marker.exists()
    builtins_eval = pickle.dumps({"x": eval}, protocol=4)  # STACK_GLOBAL builtins.eval
    with pytest.raises(CheckpointError, match=r"refused: its pickle names builtins\.eval"):
        read_checkpoint(_zip(tmp_path, builtins_eval, "eval.ckpt"))


def test_a_pickle_cannot_patch_the_classes_it_may_name(tmp_path: Path) -> None:
    import argparse

    # GLOBAL argparse.Namespace, then BUILD with (None, {"evil": 1}): setattr on the class
    payload = b"\x80\x02cargparse\nNamespace\nN}X\x04\x00\x00\x00evilK\x01s\x86b."
    with pytest.raises(CheckpointError, match="cannot be read"):
        read_checkpoint(_zip(tmp_path, payload))
    assert not hasattr(argparse.Namespace, "evil")


def test_files_that_are_not_the_checkpoint_are_one_line(tmp_path: Path) -> None:
    text = tmp_path / "model.ckpt"
    text.write_text("not a checkpoint")
    cases = {
        tmp_path / "missing.ckpt": "no such file",
        tmp_path: "not a folder",
        text: "expected a PyTorch zip checkpoint",
        _zip(tmp_path, b"\x80\x02}q\x00.", "empty.ckpt"): "with a state_dict",
        _zip(tmp_path, pickle.dumps({"state_dict": {}}), "other.ckpt"): "emb_x.0.weight",
        _zip(tmp_path, b"\x80\x02(", "cut.ckpt"): "cannot be read",
    }
    for path, message in cases.items():
        with pytest.raises(CheckpointError) as err:
            R.load_checkpoint(path)
        assert message in str(err.value) and "\n" not in str(err.value), path


# --- the network --------------------------------------------------------------------------------
def test_the_sampler_reproduces_the_release(weights) -> None:  # type: ignore[no-untyped-def]
    ex = examples("model")
    for i in range(len(ex["input"])):
        x, eps = ex["input"][i], ex["eps"][i]
        s64 = R.sample(weights, x, eps)
        assert s64.shape == (16, 120, 8) and s64.dtype == np.float64
        assert np.abs(s64 - ex["samples_f64"][i]).max() < F64["samples"]
        s32 = R.sample(weights, x, eps, np.float32)
        assert s32.dtype == np.float32
        assert np.abs(s32 - ex["samples"][i]).max() < F32["samples"]
        assert np.abs(s64 - ex["samples"][i]).max() < F32["samples"]


def test_only_the_six_oldest_history_rows_are_read(weights) -> None:  # type: ignore[no-untyped-def]
    ex = examples("model")
    net = Network(weights)
    x, eps = ex["input"][0].astype(np.float64), ex["eps"][0]
    base = net.sample(x, eps)
    newer = x.copy()
    newer[:, 6:] += 5.0  # rows 6..29: the newest 1.6 s of the history
    assert np.array_equal(net.sample(newer, eps), base)
    older = x.copy()
    older[:, 5] += 5.0
    assert np.abs(net.sample(older, eps) - base).max() > 1.0


# --- the pipeline ---------------------------------------------------------------------------
def test_history_states_and_features(pipe) -> None:  # type: ignore[no-untyped-def]
    for i in range(len(pipe["poses_real"])):
        sh = R.history_states(pipe["poses_real"][i], pipe["goal_real"], pipe["obstacle_real"])
        assert sh.dtype == np.float32 and np.array_equal(sh, pipe["state_history"][i])
        f = R.features(pipe["state_history"][i], pipe["obstacles_sim"])
        assert f.shape == (30, 8) and np.abs(f - pipe["model_input"][i]).max() < 1e-4
    fresh = R.history_states(pipe["poses_real"][1][-1:], pipe["goal_real"], pipe["obstacle_real"])
    assert np.array_equal(fresh, np.repeat(fresh[-1:], 31, axis=0))  # one pose fills it
    assert not R.features(fresh, pipe["obstacles_sim"])[:, :4].any()  # a stationary history


def test_each_stage_after_the_features(weights, pipe) -> None:  # type: ignore[no-untyped-def]
    g, obs = pipe["goal_sim"], pipe["obstacles_sim"]
    for i in range(len(pipe["poses_real"])):
        sh, eps = pipe["state_history"][i], pipe["eps"][i]
        x = np.broadcast_to(pipe["model_input"][i], (16, 30, 8))
        for sfx, tol, dt in (("_f64", F64, np.float64), ("", F32, np.float32)):
            smp = R.sample(weights, x, eps, dt)
            assert np.abs(smp - pipe["samples" + sfx][i]).max() < tol["samples"]
            wp = R.waypoints(sh, pipe["samples" + sfx][i])
            assert wp.shape == (16, 90, 4)
            assert np.abs(wp - pipe["waypoints_sim" + sfx][i]).max() < tol["waypoints"]
            steps = R.waypoint_rewards(pipe["waypoints_sim" + sfx][i], g, obs)
            if not sfx:
                assert np.abs(steps - pipe["reward_steps"][i]).max() < tol["rewards"]
            scores = steps.sum(axis=1)
            assert np.abs(scores - pipe["rewards" + sfx][i]).max() < tol["rewards"]
            assert np.argmax(scores) == pipe["best_idx" + sfx][i]
            assert np.argmax(R.waypoint_rewards(wp, g, obs).sum(1)) == pipe["best_idx" + sfx][i]


def test_the_nominal_path_end_to_end(weights, pipe) -> None:  # type: ignore[no-untyped-def]
    for i in range(len(pipe["poses_real"])):
        args = (
            pipe["poses_real"][i],
            pipe["eps"][i],
            weights,
            pipe["goal_real"],
            pipe["obstacle_real"],
        )
        path = R.nominal_path(*args)
        assert path.shape == (90, 3) and path.dtype == np.float64
        assert np.abs(path - pipe["nominal_real"][i]).max() < F32["path"]
        path32 = R.nominal_path(*args, dtype=np.float32)
        assert path32.dtype == np.float32
        assert np.abs(path32 - pipe["nominal_real"][i]).max() < F32["path"]


def test_the_path_of_the_chosen_float64_candidate(pipe) -> None:  # type: ignore[no-untyped-def]
    from agents.vrnn.sim import candidate_path

    for i in range(len(pipe["poses_real"])):
        best = pipe["best_idx_f64"][i]
        theta = float(pipe["state_history"][i][-1, 8])
        path = candidate_path(pipe["waypoints_sim_f64"][i][best], theta)
        assert np.abs(path - pipe["nominal_real_f64"][i]).max() < F64["path"]


def test_the_newest_heading_is_held_along_the_path(weights, pipe) -> None:  # type: ignore[no-untyped-def]
    i = 3
    path = R.nominal_path(
        pipe["poses_real"][i], pipe["eps"][i], weights, pipe["goal_real"], pipe["obstacle_real"]
    )
    newest = pipe["poses_real"][i][-1, 2]
    assert np.allclose(path[:, 2], newest, atol=1e-6)  # whatever the predicted "cos, sin" say


def test_a_stationary_history_still_gives_a_moving_path(weights, pipe) -> None:  # type: ignore[no-untyped-def]
    still = np.repeat(pipe["poses_real"][0][-1:], 31, axis=0)
    path = R.nominal_path(still, pipe["eps"][0], weights, pipe["goal_real"], pipe["obstacle_real"])
    step = np.hypot(*np.diff(path[:, :2], axis=0).T)
    assert np.median(step) > 0.02  # m per step: the team is predicted to move off
    start = R.history_states(still, pipe["goal_real"], pipe["obstacle_real"])[-1]
    assert np.hypot(*(path[0, :2] - pipe["poses_real"][0][-1, :2])) < 0.1, start


def test_the_reward_walls_sit_where_the_release_put_them(pipe) -> None:  # type: ignore[no-untyped-def]
    g, obs = pipe["goal_sim"], pipe["obstacles_sim"]

    def reward(x: float, y: float) -> float:
        return float(R.waypoint_rewards(np.array([[[x, y]]]), g, obs)[0, 0])

    # a phantom wall at sim x = 600 px (real y = -0.07 m, just past the obstacle)
    assert reward(600, 100) < min(reward(450, 100), reward(750, 100)) - 0.7
    # the map's far edges (x = 1200, y = 600 px) are not penalised; x = 0 and y = 0 are
    assert reward(1200, 300) > reward(0, 300) + 0.9
    assert reward(900, 600) > reward(900, 0) + 0.9


# --- MPPI's model and cost ----------------------------------------------------------------------
def test_the_unicycle_and_the_tracking_cost() -> None:
    ex = examples("cost")
    roll = UnicycleRollout(0.25)
    for i in range(len(ex["s0"])):
        s = roll(ex["s0"][i], ex["actions"][i].astype(np.float64))
        want = ex["s"][i][0]
        assert np.abs(s[..., :2] - want[..., :2]).max() < 1e-5
        dth = np.angle(np.exp(1j * (s[..., 2] - want[..., 2])))
        assert np.abs(dth).max() < 1e-5
        q = tracking_targets(ex["vrnn_prediction"][i], ex["tf_R_obj"][i], 15)
        assert np.abs(q - ex["nominal_robot_xy"][i]).max() < 1e-9
        costs = R.tracking_cost(ex["s"][i], ex["vrnn_prediction"][i], ex["tf_R_obj"][i])
        assert costs.shape == (100,) and np.abs(costs - ex["costs"][i]).max() < F32["costs"]
    with pytest.raises(ValueError, match="too short"):
        R.tracking_cost(np.zeros((4, 31, 3)), np.zeros((90, 3)), np.zeros(3))
