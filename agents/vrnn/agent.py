"""The VRNN baseline on the robot: `VrnnAgent` (Agent protocol), its settings and registry hooks.

The release's 15 Hz tick (vrnn.md §1, §7), seeing only the `Observation`:

1. the stick's pose from the wrist: tf_map_obj = tf_map_R ∘ tf_R_wr ∘ tf_wr_obj (the wrist's
   translation in the base frame, then (L/2 sin θw, -L/2 cos θw, θw));
2. its 9-dim state appended to the 31-state history, every tick;
3. stop rule: the base within 0.1 m of the goal or the stick centre within 0.25 m: (0, 0);
4. the prediction: history -> 16 x 120 sampled steps (fresh noise each tick) -> the best of
   16 candidate paths, (90, 3) in the map (`agents.vrnn.reference`);
5. MPPI (this project's `agents.icmpc.mppi.Mppi`): K = 100 rollouts of the exact unicycle,
   T = 15 steps of 0.25 s, Σ = diag(0.25, 1), v in [0, 0.3] m/s, ω in [-1, 1] rad/s, λ = 1,
   the plan drawn from N(0, Σ) once per trial and shifted each tick with the measured (v, ω)
   appended; cost Σ_i 0.95^i |p_k(i) - q_i| (`reference.tracking_cost`) plus MPPI's
   perturbation term; U[0] is the command.

What comes from the `Scene` and what is fixed. From the scene: the goal, the obstacles, the
stick's length, the wrist's position on the base, and the workspace's (x_max, y_max) corner,
from which the model's 1200 x 600 px map hangs (the lab's (1.92, 2.71) m, the release's
hard-coded value). Fixed, as released: the map's scale (215.83 px/m) and size (5.56 m of y by
2.78 m of x), the reward's constants and its walls at 600 / 1200 px (tied to the shipped
window, not to the scene's workspace), the stop radii and the MPPI parameters (overridable
with `--set vrnn.KEY=VALUE`). The model's input holds the obstacle nearest to the stick and
the reward sums over every obstacle, so several obstacles are read as the release reads them;
a scene without an obstacle, or whose workspace does not fit on the model's map, is refused.

`Decision.info` keys beside IC-MPC's planner entries (`plan_u`, `plan_xy` of the base,
`plan_frame` "base", `rollouts_xy`, `rollout_costs`, `rollout_weights`, `cost_perturbation`,
`cost_total`, `nonfinite_costs`, `stopped`, `plan_ms`, `debug_keys`):
    prediction_xy      the chosen path of the stick centre, (90, 2) m, map frame
    prediction_theta   its held heading, rad
    candidates_xy      all 16 candidate paths, (16, 90, 2) m; candidate_scores (16,) rewards
    candidate_best     index of the chosen candidate
    target_xy          the base positions the cost tracks, (T, 2) m (path points 0, 3, ...)
    cost_track         the chosen plan's tracking cost, m
    predict_ms         time of the prediction (history to path), ms
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np

from agents.config import ConfigError
from agents.geometry import stick_pose_scalar, tf_robot_obj
from agents.icmpc.dynamics import UnicycleRollout
from agents.icmpc.mppi import FloatArray, Mppi
from agents.registry import UnknownNameError
from agents.types import STOP, Decision, Observation, RobotCommand
from agents.vrnn import reference
from agents.vrnn.network import STEPS, Z_DIM, Network
from agents.vrnn.settings import (
    ENV_CHECKPOINT,
    VrnnConfig,
    build_config,
    checkpoint_path,
    load_network,
)
from agents.vrnn.sim import (
    BATCH,
    SIM_EXTENT,
    History,
    candidate_path,
    state_rows,
    to_real_xy,
    to_sim_xy,
    tracking_targets,
)

if TYPE_CHECKING:
    from scenes.model import Scene

__all__ = ["DEBUG_KEYS", "ENV_CHECKPOINT", "VrnnAgent", "VrnnConfig", "check_scene", "make_vrnn"]

# heavy entries a recording keeps only with --debug
DEBUG_KEYS = (
    "plan_u",
    "rollouts_xy",
    "rollout_costs",
    "rollout_weights",
    "candidates_xy",
    "prediction_xy",
)


def _check_finite(obs: Observation) -> None:
    values = (*obs.tf_map_robot, *obs.v_robot, obs.wrist_yaw)
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f"non-finite observation at t = {obs.t:.3f} s: {obs}")


def check_scene(scene: Scene, name: str = "vrnn") -> tuple[float, float]:
    """The corner (x_max, y_max) m the model's map hangs from in `scene`.

    Raises:
        ConfigError: a scene without obstacles, or a workspace larger than the model's map.
    """
    ws = scene.workspace
    if not scene.obstacles:
        raise ConfigError(
            f"{name}: the VRNN's input holds the nearest obstacle; scene {scene.name!r} has none"
        )
    w, h = ws.x_max - ws.x_min, ws.y_max - ws.y_min
    if w > SIM_EXTENT[1] + 1e-6 or h > SIM_EXTENT[0] + 1e-6:
        raise ConfigError(
            f"{name}: the VRNN knows the study's {SIM_EXTENT[1]} x {SIM_EXTENT[0]} m map "
            f"(x by y); scene {scene.name!r} has a {w:.2f} x {h:.2f} m workspace"
        )
    return (ws.x_max, ws.y_max)


class VrnnAgent:
    """The VRNN baseline: the release's learned path predictor, tracked by MPPI.

    Args:
        config: the settings (`VrnnConfig`); `checkpoint` is what `network` was read from.
        network: the VRNN's layers, prepared in `config.dtype` (`load_network`).
        name: the agent's name in recordings.
    """

    def __init__(self, config: VrnnConfig, network: Network, name: str = "vrnn") -> None:
        self.config, self.network, self.name = config, network, name
        self.history = History()
        self.mppi: Mppi | None = None
        self._scene: Scene | None = None
        self._path = np.zeros((90, 3))
        self._tf_R_obj = np.zeros(3)

    def reset(self, scene: Scene, start: str, rng: np.random.Generator) -> None:
        """Prepare for a trial: an empty history and a fresh plan (one draw from N(0, Sigma))."""
        cfg = self.config
        self.corner = check_scene(scene, self.name)
        self._scene = scene
        self.goal = np.asarray(scene.goal, dtype=np.float64)
        self.goal_sim = to_sim_xy(self.goal, self.corner).astype(np.float32)
        self.obstacles_sim = to_sim_xy(scene.obstacle_centres(), self.corner).astype(np.float32)
        self.history.clear()
        mppi_rng, self.noise_rng = rng.spawn(2)
        self.mppi = Mppi(
            np.array([cfg.noise_v, cfg.noise_omega]),
            cfg.samples,
            cfg.horizon,
            mppi_rng,
            temperature=cfg.temperature,
            u_min=np.array([cfg.v_min, -cfg.omega_max]),
            u_max=np.array([cfg.v_max, cfg.omega_max]),
            rollout=UnicycleRollout(cfg.dt),
            cost=self._cost,
        )

    def _cost(self, states: FloatArray, V: FloatArray) -> FloatArray:
        return reference.tracking_cost(states[..., :3], self._path, self._tf_R_obj)

    def act(self, obs: Observation) -> Decision:
        """One tick: history, stop rule, prediction, MPPI; the first control and the info."""
        t0 = time.perf_counter()
        if self.mppi is None or self._scene is None:
            raise RuntimeError(f"{self.name}: act() before reset()")
        cfg, scene = self.config, self._scene
        _check_finite(obs)
        obj = stick_pose_scalar(obs.tf_map_robot, scene.wrist_xy, obs.wrist_yaw, scene.stick_length)
        self.history.append(state_rows(obj, self.goal_sim, self.obstacles_sim, self.corner)[0])
        x, y, _ = obs.tf_map_robot
        gx, gy = self.goal
        if (
            math.hypot(x - gx, y - gy) < cfg.stop_base_radius
            or math.hypot(obj[0] - gx, obj[1] - gy) < cfg.stop_object_radius
        ):
            return Decision(STOP, {"stopped": True, "plan_ms": 1e3 * (time.perf_counter() - t0)})
        info = self.predict()
        t1 = time.perf_counter()
        self._tf_R_obj = tf_robot_obj(np.asarray(scene.wrist_xy), obs.wrist_yaw, scene.stick_length)
        state0 = np.array(obs.tf_map_robot, dtype=np.float64)
        u = self.mppi.command(state0, u_last=np.array(obs.v_robot, dtype=np.float64))
        info.update(self._plan_info(state0))
        info["predict_ms"] = 1e3 * (t1 - t0)
        info["plan_ms"] = 1e3 * (time.perf_counter() - t0)
        return Decision(RobotCommand(float(u[0]), float(u[1])), info)

    def predict(self) -> dict[str, Any]:
        """The prediction from the history as it stands: features `(30, 8)`, 16 x 120 sampled
        steps with fresh noise, 16 candidate paths `(16, 90, 4)` px and their rewards; the best
        becomes `self._path` `(90, 3)` (map frame, m and rad). Returns the prediction's info
        entries (see the module docstring)."""
        sh = self.history.array()
        x = np.broadcast_to(reference.features(sh, self.obstacles_sim, np.float32), (BATCH, 30, 8))
        eps = self.noise_rng.standard_normal((STEPS, BATCH, Z_DIM))
        wp = reference.waypoints(sh, self.network.sample(x, eps))
        scores = reference.waypoint_rewards(wp, self.goal_sim, self.obstacles_sim).sum(axis=1)
        best = int(np.argmax(scores))
        self._path = candidate_path(wp[best], float(sh[-1, 8]), self.corner).astype(np.float64)
        return {
            "stopped": False,
            "prediction_xy": self._path[:, :2].copy(),
            "prediction_theta": float(self._path[0, 2]),
            "candidates_xy": to_real_xy(wp[..., :2], self.corner).astype(np.float64),
            "candidate_scores": scores,
            "candidate_best": best,
        }

    def _plan_info(self, state0: FloatArray) -> dict[str, Any]:
        """The chosen plan, a subset of the samples and the plan's cost, after `command`."""
        assert self.mppi is not None and self.mppi.last is not None
        step, k = self.mppi.last, min(self.config.show_rollouts, self.mppi.K)
        plan = self.mppi.plan_rollout(state0)
        track = float(self._cost(plan[None], self.mppi.U[None])[0])
        pert = float(step.weights @ step.perturbation)
        return {
            "plan_u": self.mppi.U.copy(),
            "plan_xy": plan[:, :2].copy(),
            "plan_frame": "base",
            "target_xy": tracking_targets(self._path, self._tf_R_obj, self.mppi.T),
            "rollouts_xy": step.states[:k, :, :2].copy(),
            "rollout_costs": step.costs[:k].copy(),
            "rollout_weights": step.weights[:k].copy(),
            "cost_track": track,
            "cost_perturbation": pert,
            "cost_total": track + pert,
            "nonfinite_costs": step.nonfinite,
            "debug_keys": DEBUG_KEYS,
        }


def make_vrnn(variant: str | None, overrides: Mapping[str, Mapping[str, Any]]) -> VrnnAgent:
    """Registry factory: `vrnn`, with `--set vrnn.KEY=VALUE`; reads the checkpoint now.

    Raises:
        UnknownNameError: a variant. ConfigError: a bad setting or checkpoint.
    """
    if variant is not None:
        raise UnknownNameError(f"unknown robot 'vrnn:{variant}'; expected vrnn")
    cfg = build_config(overrides.get("vrnn"))
    path, source = checkpoint_path(cfg)
    network = load_network(path, cfg.dtype, source)
    return VrnnAgent(replace(cfg, checkpoint=str(path)), network)
