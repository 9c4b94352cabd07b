"""IC-MPC on the robot: the `IcmpcAgent` (Agent protocol) and its registry factory.

Three profiles, chosen by `IcmpcConfig.profile`:

* `reference` (method.md §4), the controller as released: MPPI over the base only (exact
  unicycle arcs), the stick rigid with the base (wrist pose and yaw frozen at their measured
  values), the person's velocity held constant, J_obs on the base, the reference posterior's
  entropy at the object centre, terminal |base_T - g|^2, no discount, stop rule. One obstacle.
* `paper` (§5), the controller as the paper states it: the quasistatic stick model of
  `agents.icmpc.dynamics.StickRollout` (the wrist end moves with the base, the person's end
  with their constant predicted velocity), the paper's costs on the stick centre
  (`agents.icmpc.costs.PaperCost`, with the workspace as a constraint), the paper's posterior
  with path memory and the robot's velocity as its action, discount 0.95 from k = 0, stop once
  the stick is in the goal region. Any number of obstacles. `agents.icmpc.paper` says why.
* `carry`, beyond the paper: rollouts of the whole team (`agents.icmpc.team.TeamRollout`: the
  Stretch's wheels, the free wrist with its stops, the stick, the person's end; the person's
  velocity turning toward the paper's most likely action of the side their own action makes
  likelier, `Intent`) and costs on what can hit something (`agents.icmpc.team_cost.TeamCost`:
  the swept stick, base and person against every obstacle, the workspace before the geofence,
  the goal reached by any point of the stick, the paper's entropy). The rollouts start from the
  person's velocity over the last `person_window` s, and the MPPI update averages the samples
  that pass the active obstacle on the side of the cheapest one (`TeamCost.sides`,
  `Mppi(classes=...)`). `config.carry_config` has its settings. Any number of obstacles.

The agent sees the `Observation` and the `Scene` only. The stick pose comes from the wrist
through `agents.geometry`. The person's velocity is estimated as in the study, by a finite
difference of the tracked position over at least 0.1 s (`VelocityEstimator`).

Each tick's `Decision.info` (belief, plan, cost terms; the keys the HUD and the recorder read)
is built by `agents.icmpc.info`, which documents every key; `DEBUG_KEYS` is re-exported here.
"""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Mapping
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np

from agents.config import ConfigError
from agents.geometry import segment_distance, stick_ends, stick_pose_scalar, tf_robot_obj
from agents.icmpc import paper, reference, winding
from agents.icmpc.config import (
    PROFILES,
    VELOCITY_SOURCES,
    IcmpcConfig,
    build_config,
    profile_config,
)
from agents.icmpc.costs import PaperCost
from agents.icmpc.dynamics import StickRollout
from agents.icmpc.info import DEBUG_KEYS, belief_info, plan_info
from agents.icmpc.intent import person_intent
from agents.icmpc.mppi import FloatArray, Mppi
from agents.icmpc.planner import build_planner, team_weights
from agents.icmpc.team import UX, UY, TeamRollout
from agents.icmpc.team_cost import TeamCost
from agents.types import STOP, Decision, Observation, RobotCommand

if TYPE_CHECKING:
    from scenes.model import Scene

__all__ = [
    "DEBUG_KEYS",
    "PROFILES",
    "VELOCITY_SOURCES",
    "IcmpcAgent",
    "IcmpcConfig",
    "VelocityEstimator",
    "build_config",
    "make_icmpc",
    "profile_config",
]


def _check_finite(obs: Observation, measured: bool) -> None:
    """Refuse an observation with NaN or inf before it reaches the memories (winding, velocity)."""
    values: tuple[float, ...] = (
        *obs.tf_map_robot,
        *obs.v_robot,
        obs.wrist_yaw,
        *obs.tf_map_human,
        obs.mocap_age,
    )
    if measured:
        values += tuple(obs.v_map_human)
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f"non-finite observation at t = {obs.t:.3f} s: {obs}")


class VelocityEstimator:
    """The person's velocity as a finite difference of tracked positions over >= `window` s.

    Each tick adds the tracked position stamped with its capture time (obs.t - mocap_age).
    The estimate is (p_now - p_then) / (t_now - t_then) with p_then the newest sample at least
    `window` s older than p_now: at a 15 Hz control rate and window = 0.1 s it spans two ticks
    (0.133 s), refreshed every tick. Until such a sample exists the estimate is zero.
    """

    def __init__(self, window: float = 0.1) -> None:
        self.window = float(window)
        self._hist: deque[tuple[float, float, float]] = deque()
        self.v = (0.0, 0.0)

    def reset(self) -> None:
        """Forget the history."""
        self._hist.clear()
        self.v = (0.0, 0.0)

    def update(self, t: float, x: float, y: float) -> tuple[float, float]:
        """Add a sample (s, m, m); return the velocity estimate (m/s, m/s)."""
        if self._hist and t <= self._hist[-1][0]:
            return self.v  # no new capture: keep the estimate
        self._hist.append((t, x, y))
        tol = 1e-9
        while len(self._hist) >= 2 and t - self._hist[1][0] >= self.window - tol:
            self._hist.popleft()  # keep only the newest sample old enough
        t0, x0, y0 = self._hist[0]
        if t - t0 >= self.window - tol and t > t0:
            self.v = ((x - x0) / (t - t0), (y - y0) / (t - t0))
        return self.v


class IcmpcAgent:
    """IC-MPC (and, with w_ent = 0, Vanilla-MPC) for the Stretch carrying a stick.

    Args:
        config: the planner's parameters (`IcmpcConfig`, e.g. `profile_config("paper")`).
        name: the agent's name in recordings.
    """

    def __init__(self, config: IcmpcConfig | None = None, name: str = "icmpc") -> None:
        self.config = config or IcmpcConfig()
        self.name = name
        self.mppi: Mppi | None = None
        self.velocity = VelocityEstimator(self.config.velocity_window)
        self._scene: Scene | None = None

    # -- setup ---------------------------------------------------------------------------------
    def reset(self, scene: Scene, start: str, rng: np.random.Generator) -> None:
        """Prepare for a trial: a fresh plan (one draw from N(0, Sigma)) and empty memories."""
        cfg = self.config
        self._scene = scene
        self.obstacles = scene.obstacle_centres()
        self.goal = np.asarray(scene.goal, dtype=np.float64)
        m = self.obstacles.shape[0]
        if cfg.profile == "reference" and m > 1:
            raise ConfigError(
                f"{self.name}: the reference profile models one obstacle, scene {scene.name!r} "
                f"has {m}; use the paper profile ({self.name.split(':')[0]}:paper) for several"
            )
        self.labels = tuple(winding.strategy_label(s) for s in winding.strategies(m))
        self.rollout_model, self.cost, self.mppi = build_planner(cfg, scene, rng)
        self.tracker = winding.WindingTracker(self.obstacles, self.goal)
        self.velocity = VelocityEstimator(cfg.velocity_window)
        self.pace = VelocityEstimator(cfg.person_window)

    RETUNABLE = ("w_obs", "w_ent", "w_goal", "clearance", "samples", "temperature")

    def retune(self, **changes: Any) -> IcmpcConfig:
        """Change cost weights, clearance, sample count or temperature during a trial.

        Used by live tuning: the next plan uses the new values and keeps the warm-started plan
        and the trial's memories. Only `RETUNABLE` fields; the new config is validated as at
        construction. Returns the new config (also `self.config`).

        Raises:
            ValueError: another field, or an invalid value (the config is left unchanged).
        """
        bad = sorted(set(changes) - set(self.RETUNABLE))
        if bad:
            raise ValueError(f"{', '.join(bad)}: not tunable live; expected {self.RETUNABLE}")
        cfg = replace(self.config, **changes)
        self.config = cfg
        if self.mppi is None:
            return cfg
        if isinstance(self.cost, TeamCost):
            self.cost.k = team_weights(cfg)
        else:
            self.cost.w_obs, self.cost.w_ent = float(cfg.w_obs), float(cfg.w_ent)
            self.cost.w_goal, self.cost.clearance = float(cfg.w_goal), float(cfg.clearance)
        self.mppi.K, self.mppi.lam = int(cfg.samples), float(cfg.temperature)
        return cfg

    # -- one tick --------------------------------------------------------------------------------
    def act(self, obs: Observation) -> Decision:
        """Plan from `obs`; return the first control of the plan and the info for the HUD."""
        t0 = time.perf_counter()
        if self.mppi is None or self._scene is None:
            raise RuntimeError(f"{self.name}: act() before reset()")
        cfg, scene = self.config, self._scene
        _check_finite(obs, cfg.human_velocity == "measured")
        x, y, th = obs.tf_map_robot
        v_h = self._human_velocity(obs)
        obj = stick_pose_scalar(obs.tf_map_robot, scene.wrist_xy, obs.wrist_yaw, scene.stick_length)
        p_now = np.array(obj[:2])
        w_now = self.tracker.update(p_now)
        v_r = float(obs.v_robot[0])  # odometry's forward speed, m/s (finite: checked above)
        post = self._posterior_now(p_now, th, v_r, v_h, w_now)
        info = belief_info(cfg.profile, self.labels, post, w_now, v_h)
        if self._done(obs, obj):
            info.update(stopped=True, plan_ms=1e3 * (time.perf_counter() - t0))
            return Decision(STOP, info)
        if isinstance(self.rollout_model, TeamRollout):
            v_pace = self._person_pace(obs, v_h)
            state0 = self.rollout_model.start(obs.tf_map_robot, obs.v_robot, obs.wrist_yaw, v_pace)
            self.rollout_model.intent = person_intent(
                self.config, self.obstacles, self.goal, p_now, w_now, v_pace, state0[UX : UY + 1]
            )
        else:
            state0 = np.array([x, y, th])
        self._set_context(obs, p_now, w_now, v_h, state0)
        u = self.mppi.command(state0, u_last=np.array(obs.v_robot, dtype=np.float64))
        info.update(plan_info(self.mppi, self.cost, cfg, state0))
        info["plan_ms"] = 1e3 * (time.perf_counter() - t0)
        return Decision(RobotCommand(float(u[0]), float(u[1])), info)

    def _human_velocity(self, obs: Observation) -> tuple[float, float]:
        if self.config.human_velocity == "measured":
            return (float(obs.v_map_human[0]), float(obs.v_map_human[1]))
        hx, hy, _ = obs.tf_map_human
        return self.velocity.update(obs.t - obs.mocap_age, hx, hy)

    def _person_pace(self, obs: Observation, v_h: tuple[float, float]) -> tuple[float, float]:
        """The person's velocity the carry rollouts start from: over `person_window` s (a
        person who walks in bursts keeps their heading through the pauses), or `v_h`."""
        if self.config.person_window <= self.config.velocity_window:
            return v_h
        hx, hy, _ = obs.tf_map_human
        return self.pace.update(obs.t - obs.mocap_age, hx, hy)

    def _done(self, obs: Observation, obj: tuple[float, float, float]) -> bool:
        """The stop rule. Reference: the release's (the base within `stop_base_radius` of the
        goal or the stick centre within `stop_object_radius`). Paper: the task is done once
        any point of the stick is within the scene's goal radius (the paper's success)."""
        cfg, scene = self.config, self._scene
        assert scene is not None
        gx, gy = self.goal
        if cfg.profile == "reference":
            x, y, _ = obs.tf_map_robot
            return (
                math.hypot(x - gx, y - gy) < cfg.stop_base_radius
                or math.hypot(obj[0] - gx, obj[1] - gy) < cfg.stop_object_radius
            )
        (ax, ay), (bx, by) = stick_ends(np.array(obj), scene.stick_length)
        return segment_distance(ax, ay, bx, by, gx, gy) <= scene.goal_radius

    def _posterior_now(
        self,
        p_now: FloatArray,
        th: float,
        v_r: float,
        v_h: tuple[float, float],
        w_now: FloatArray,
    ) -> FloatArray:
        """The posterior the planner's cost sees at the current state, `(2^m,)`: the robot's
        action is its unit heading (reference) or its velocity, odometry speed v_r (paper)."""
        m = self.obstacles.shape[0]
        if m == 0:
            return np.ones(1)
        if self.config.profile != "reference":
            u = (v_r * math.cos(th), v_r * math.sin(th))
            out: FloatArray = paper.posterior(p_now, v_h, u, w_now, self.obstacles, self.goal)[0]
            return out
        heading = (math.cos(th), math.sin(th))
        return reference.posterior(p_now, v_h, heading, self.obstacles[0], self.goal)[0]

    def _set_context(
        self,
        obs: Observation,
        p_now: FloatArray,
        w_now: FloatArray,
        v_h: tuple[float, float],
        state0: FloatArray,
    ) -> None:
        scene = self._scene
        assert scene is not None
        ws, cfg = scene.workspace, self.config
        bounds = (ws.x_min, ws.x_max, ws.y_min, ws.y_max)
        margins = (cfg.bound_margin_base, cfg.bound_margin_stick)
        if isinstance(self.cost, TeamCost):
            self.cost.context(
                state0,
                self.obstacles,
                w_now,
                scene.goal,
                scene.goal_radius,
                scene.stick_length,
                bounds,
                margins,
                math.hypot(*scene.wrist_xy),
            )
            return
        if isinstance(self.cost, PaperCost):
            assert isinstance(self.rollout_model, StickRollout)
            tf_obj = np.array(
                stick_pose_scalar(
                    obs.tf_map_robot, scene.wrist_xy, obs.wrist_yaw, scene.stick_length
                )
            )
            _, hand = stick_ends(tf_obj, scene.stick_length)
            self.rollout_model.context(scene.wrist_xy, hand, v_h, scene.stick_length)
            self.cost.context(
                self.obstacles,
                self.goal,
                p_now,
                w_now,
                v_h,
                scene.stick_length,
                obs.tf_map_robot[2],
                bounds,
                margins,
            )
        else:
            r = tf_robot_obj(np.asarray(scene.wrist_xy), obs.wrist_yaw, scene.stick_length)
            self.cost.context(self.obstacles, self.goal, r[:2], v_h)


def profile_name(base: str, cfg: IcmpcConfig) -> str:
    """`icmpc` for the reference profile, `icmpc:paper`, `icmpc:carry` for the others."""
    return base if cfg.profile == "reference" else f"{base}:{cfg.profile}"


def make_icmpc(variant: str | None, overrides: Mapping[str, Mapping[str, Any]]) -> IcmpcAgent:
    """Registry factory: `icmpc` (reference profile), `icmpc:paper` or `icmpc:carry`;
    `--set icmpc.KEY=V`."""
    cfg = build_config(variant, overrides.get("icmpc"), "icmpc")
    return IcmpcAgent(cfg, profile_name("icmpc", cfg))
