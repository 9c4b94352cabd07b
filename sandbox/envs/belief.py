"""The robot's belief over the passing strategies, for an environment's info and reward.

A controller that reports one (IC-MPC: `posterior`, `entropy_bits` in its decision info) is
read; otherwise (the robot is the learner) `BeliefObserver` infers it from each observation as
IC-MPC does: the stick's centre from the base pose and wrist yaw, the winding of its path so
far, the person's measured velocity and the base heading, through the reference inference
(one obstacle) or the paper's (several). Map frame, SI units.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from agents.geometry import stick_pose_scalar
from agents.icmpc import paper, reference, winding
from agents.types import Observation
from scenes.model import Scene

__all__ = ["BeliefObserver", "reported_belief"]


def reported_belief(info: Mapping[str, Any]) -> dict[str, Any] | None:
    """The belief a controller put in its decision info, or None."""
    if "posterior" not in info:
        return None
    return {
        "strategies": tuple(info.get("strategies", ())),
        "posterior": tuple(float(p) for p in info["posterior"]),
        "entropy_bits": float(info.get("entropy_bits", math.nan)),
        "mode": info.get("mode"),
        "source": "robot",
    }


class BeliefObserver:
    """IC-MPC's inference, run beside a robot that does not report a belief.

    Args:
        scene: the task (obstacles, goal, wrist position, stick length).
        profile: "reference" (one obstacle) or "paper"; a scene with several obstacles always
            uses the paper's inference.
    """

    def __init__(self, scene: Scene, profile: str = "reference") -> None:
        self.scene = scene
        self.obstacles = scene.obstacle_centres()
        self.goal = np.asarray(scene.goal, dtype=np.float64)
        m = self.obstacles.shape[0]
        self.paper = profile == "paper" or m > 1
        self.labels = tuple(winding.strategy_label(s) for s in winding.strategies(m))
        self.tracker = winding.WindingTracker(self.obstacles, self.goal)

    def reset(self) -> None:
        """Forget the stick's path (a new episode)."""
        self.tracker.reset()

    def update(self, obs: Observation) -> dict[str, Any] | None:
        """The belief after `obs` (call once per control period); None without obstacles."""
        if self.obstacles.shape[0] == 0:
            return None
        sc = self.scene
        x, y, th = obs.tf_map_robot
        obj = stick_pose_scalar(obs.tf_map_robot, sc.wrist_xy, obs.wrist_yaw, sc.stick_length)
        p_now = np.array(obj[:2])
        w_now = self.tracker.update(p_now)
        v_h = (float(obs.v_map_human[0]), float(obs.v_map_human[1]))
        heading = (math.cos(th), math.sin(th))
        if self.paper:
            post = paper.posterior(p_now, v_h, heading, w_now, self.obstacles, self.goal)[0]
        else:
            post = reference.posterior(p_now, v_h, heading, self.obstacles[0], self.goal)[0]
        k = int(np.argmax(post))
        return {
            "strategies": self.labels,
            "posterior": tuple(float(p) for p in post),
            "entropy_bits": float(reference.entropy_bits(post[None])[0]),
            "mode": self.labels[k],
            "source": "observer",
        }
