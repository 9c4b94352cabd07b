"""The PettingZoo environment: the robot and the person both as agents, stepping together.

Each step is one control period: the robot's (v, omega) is its decision for the period (through
the safety layer, as every controller's), the person's velocity (in units of
world.person_max_speed) is held over its ticks. Both get the team's reward and the same
observation (what the Stretch and motion capture measure).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from pettingzoo import ParallelEnv

from sandbox.envs import spaces as env_spaces
from sandbox.envs.frontend import RENDER_MODES, Frontend

__all__ = ["AGENTS", "CotransportParallelEnv", "parallel_env"]

AGENTS = ("robot", "person")


class CotransportParallelEnv(ParallelEnv[str, Any, np.ndarray]):
    """Robot and person as the two agents of a PettingZoo `ParallelEnv`.

    Args: as `sandbox.envs.single.CotransportEnv`, without `role`.
    """

    metadata: dict[str, Any] = {
        "render_modes": list(RENDER_MODES),
        "render_fps": 15,
        "name": "cotransport_v0",
        "is_parallelizable": True,
    }

    def __init__(
        self,
        config: Mapping[str, Any] | None = None,
        render_mode: str | None = None,
        record_dir: str | None = None,
        defaults: Mapping[str, Any] | None = None,
    ) -> None:
        self.front = Frontend("both", config, defaults, render_mode, record_dir)
        self.render_mode = render_mode
        self.possible_agents = list(AGENTS)
        self.agents: list[str] = []
        self._np_random, _ = seeding.np_random(None)
        self._define_spaces()

    def _define_spaces(self) -> None:
        f = self.front
        self.observation_spaces = {a: f.observation for a in AGENTS}
        self.action_spaces = {"robot": f.robot_action, "person": f.person_action}
        self.metadata = {**type(self).metadata, "render_fps": f.render_fps}

    def observation_space(self, agent: str) -> spaces.Space[Any]:
        """The agent's observation space (the same for both)."""
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Space[Any]:
        """The robot's (v, omega) or the person's velocity / person_max_speed."""
        return self.action_spaces[agent]

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:
        """Start an episode (as `CotransportEnv.reset`)."""
        f = self.front
        if options:
            f.options(options)
            self._define_spaces()
        seed = f.first_seed(seed)
        if seed is not None:
            self._np_random, _ = seeding.np_random(seed)
        obs, info = f.start_episode(seed, self._np_random)
        self.agents = list(AGENTS)
        if self.render_mode == "human":
            f.render()
        return {a: f.observe(obs) for a in AGENTS}, {a: dict(info) for a in AGENTS}

    def step(
        self, actions: Mapping[str, Any]
    ) -> tuple[
        dict[str, Any],
        dict[str, float],
        dict[str, bool],
        dict[str, bool],
        dict[str, dict[str, Any]],
    ]:
        """One control period with both agents' actions (a missing one holds its last)."""
        f = self.front
        robot = actions.get("robot")
        person = actions.get("person")
        speed = f.episode.world.person_max_speed
        result = f.episode.step(
            robot_cmd=None if robot is None else env_spaces.robot_command(robot),
            person_cmd=None if person is None else env_spaces.human_command(person, speed),
        )
        f.after_step()
        agents = list(self.agents)
        if result.terminated or result.truncated:
            self.agents = []
        if self.render_mode == "human":
            f.render()
        return (
            {a: f.observe(result.obs) for a in agents},
            {a: result.reward for a in agents},
            {a: result.terminated for a in agents},
            {a: result.truncated for a in agents},
            {a: dict(result.info) for a in agents},
        )

    def render(self) -> np.ndarray | None:  # type: ignore[override]
        """The frame ("rgb_array"), or draw the window ("human")."""
        return self.front.render()

    def close(self) -> None:
        """End an unfinished episode (recorded as aborted) and close the window."""
        self.front.close()


def parallel_env(
    config: Mapping[str, Any] | None = None,
    render_mode: str | None = None,
    record_dir: str | None = None,
) -> CotransportParallelEnv:
    """The PettingZoo `ParallelEnv` of the task (agents `robot` and `person`)."""
    return CotransportParallelEnv(config, render_mode, record_dir)
