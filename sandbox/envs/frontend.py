"""What the Gymnasium and the PettingZoo environments share: configuring (and reconfiguring on
`reset(options={"config": ...})`), seeding, drawing the start, the spaces and the view.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from gymnasium import spaces

from agents.config import ConfigError
from agents.types import Observation
from sandbox.envs import spaces as env_spaces
from sandbox.envs.episode import Episode
from sandbox.envs.settings import EnvSettings, parse_config

__all__ = ["RENDER_MODES", "Frontend"]

RENDER_MODES = ("human", "rgb_array")


class Frontend:
    """The configured trials, their spaces and their view, for one environment object.

    Args:
        role: "robot", "person" or "both". defaults: config keys a registered id sets (the
            scene); `config` wins key by key. render_mode: None, "human" or "rgb_array".
        record_dir: record every episode under this folder (run directories).
    """

    def __init__(
        self,
        role: str,
        config: Mapping[str, Any] | None,
        defaults: Mapping[str, Any] | None,
        render_mode: str | None,
        record_dir: str | None,
    ) -> None:
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise ConfigError(
                f"render_mode: expected one of {', '.join(RENDER_MODES)} or None, "
                f"got {render_mode!r}"
            )
        if record_dir is not None and not isinstance(record_dir, str):
            record_dir = str(record_dir)
        self.role, self.defaults = role, dict(defaults or {})
        self.render_mode, self.record_dir = render_mode, record_dir
        self._view: Any = None
        self.trail: list[tuple[float, float]] = []
        self.configure(config)

    def configure(self, config: Mapping[str, Any] | None) -> None:
        """Check `config` and build its trials; on an error nothing changes."""
        if config is not None and not isinstance(config, Mapping):
            raise ConfigError(f"config: expected a dict of settings, got {config!r}")
        settings = parse_config({**self.defaults, **(config or {})}, self.role)
        episode = Episode(settings, self.record_dir)
        old = getattr(self, "episode", None)
        if old is not None:
            old.close("aborted", "the environment was reconfigured before the episode ended")
        self.settings: EnvSettings = settings
        self.episode = episode
        self.seeded = False
        self.close_view()
        icmpc = episode.icmpc
        self.robot_action = env_spaces.action_space(
            "robot", icmpc.v_min, icmpc.v_max, icmpc.omega_max
        )
        self.person_action = env_spaces.action_space("person", 0.0, 0.0, 0.0)
        self.observation: spaces.Space[Any] = env_spaces.observation_space(
            episode.scene, settings.spec.max_time, settings.observation
        )
        self.render_fps = episode.tick_hz / episode.ticks_per_step

    def options(self, options: Mapping[str, Any] | None) -> None:
        """Apply reset options: `{"config": {...}}` reconfigures (other keys are not read, as
        Gymnasium and PettingZoo leave options to each environment)."""
        if options and options.get("config") is not None:
            self.configure(options["config"])

    def first_seed(self, seed: int | None) -> int | None:
        """The seed to reset with: the given one, else the config's on the first reset."""
        if seed is None and not self.seeded and self.settings.seed is not None:
            seed = self.settings.seed
        self.seeded = self.seeded or seed is not None
        return seed

    def start_episode(
        self, seed: int | None, rng: np.random.Generator
    ) -> tuple[Observation, dict[str, Any]]:
        """Reset the trial: `seed` (else one drawn from `rng`) and a start drawn from `rng`."""
        s = self.settings
        start = s.starts[0]
        if len(s.starts) > 1:
            start = s.starts[int(rng.choice(len(s.starts), p=np.asarray(s.weights)))]
        episode_seed = seed if seed is not None else int(rng.integers(0, 2**31 - 1))
        obs, info = self.episode.reset(episode_seed, start)
        self.trail = [self._stick_xy()]
        return obs, info

    def after_step(self) -> None:
        """Extend the stick's drawn path (only when drawing)."""
        if self.render_mode is not None:
            self.trail.append(self._stick_xy())

    def _stick_xy(self) -> tuple[float, float]:
        runner = self.episode.runner
        if runner is None or "stick" not in runner.truth:
            return (0.0, 0.0)
        x, y, _ = runner.truth["stick"]
        return (float(x), float(y))

    def observe(self, obs: Observation) -> Any:
        """The observation in the configured form (new arrays)."""
        if self.settings.observation == "box":
            return env_spaces.box_observation(obs)
        return env_spaces.dict_observation(obs)

    def render(self) -> np.ndarray | None:
        """Draw the current state (see `sandbox.ui.env_view`)."""
        if self.render_mode is None:
            return None
        if self._view is None:
            from sandbox.ui.env_view import EnvView

            self._view = EnvView(self.episode.scene, self.render_mode, self.render_fps)
        frame: np.ndarray | None = self._view.frame(self.episode.current_tick(), self.trail)
        return frame

    def close_view(self) -> None:
        """Close the window, if one is open."""
        if self._view is not None:
            self._view.close()
            self._view = None

    def close(self) -> None:
        """End an unfinished episode (recorded as aborted) and close the view; safe twice."""
        self.episode.close()
        self.close_view()
