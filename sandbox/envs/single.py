"""The Gymnasium environments: the robot as the agent (the person simulated) or the person as
the agent (the robot runs a controller). See the README's environment section for the spaces,
the reward and the registered ids.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np

from agents.config import ConfigError
from sandbox.envs import spaces as env_spaces
from sandbox.envs.frontend import RENDER_MODES, Frontend

__all__ = ["CotransportEnv"]


class CotransportEnv(gym.Env[Any, np.ndarray]):
    """One role of the co-transport task as a Gymnasium environment.

    Args:
        config: the trial's settings (scene, start, human or robot, seed, max_time, any
            settings section as a nested dict) and the environment's (reward, observation,
            ticks_per_step, metrics, belief); see `sandbox.envs.settings`.
        role: "robot" (actions are the robot's (v, omega)) or "person" (the person's
            velocity in units of world.person_max_speed).
        render_mode: None, "human" (the play window) or "rgb_array".
        record_dir: record every episode there as a run directory (replay, check, analysis).
        defaults: config a registered id sets (its scene); `config` wins key by key.

    Raises:
        ConfigError: a bad config, one line naming the key (a ValueError).
    """

    metadata: dict[str, Any] = {"render_modes": list(RENDER_MODES), "render_fps": 15}

    def __init__(
        self,
        config: Mapping[str, Any] | None = None,
        role: str = "robot",
        render_mode: str | None = None,
        record_dir: str | None = None,
        defaults: Mapping[str, Any] | None = None,
    ) -> None:
        if role not in ("robot", "person"):
            raise ConfigError(f"role: expected 'robot' or 'person', got {role!r}")
        self.front = Frontend(role, config, defaults, render_mode, record_dir)
        self.role = role
        self.render_mode = render_mode
        self._define_spaces()

    def _define_spaces(self) -> None:
        f = self.front
        self.observation_space = f.observation
        self.action_space = f.robot_action if self.role == "robot" else f.person_action
        self.metadata = {**type(self).metadata, "render_fps": f.render_fps}

    @property
    def settings(self) -> Any:
        """The checked config (`sandbox.envs.settings.EnvSettings`)."""
        return self.front.settings

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        """Start an episode. `options={"config": {...}}` reconfigures first (the spaces may
        change with it); `seed` is the episode's seed (as `rollout --seed`)."""
        f = self.front
        if options:
            f.options(options)
            self._define_spaces()
        seed = f.first_seed(seed)
        super().reset(seed=seed)
        obs, info = f.start_episode(seed, self.np_random)
        if self.render_mode == "human":
            f.render()
        return f.observe(obs), info

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        """One control period (`ticks_per_step` ticks) with `action`."""
        f = self.front
        if self.role == "robot":
            result = f.episode.step(robot_cmd=env_spaces.robot_command(action))
        else:
            speed = f.episode.world.person_max_speed
            result = f.episode.step(person_cmd=env_spaces.human_command(action, speed))
        f.after_step()
        if self.render_mode == "human":
            f.render()
        return (
            f.observe(result.obs),
            result.reward,
            result.terminated,
            result.truncated,
            result.info,
        )

    def render(self) -> np.ndarray | None:  # type: ignore[override]
        """The frame ("rgb_array"), or draw the window ("human")."""
        return self.front.render()

    def close(self) -> None:
        """End an unfinished episode (recorded as aborted) and close the window."""
        self.front.close()
