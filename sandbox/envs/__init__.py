"""The sandbox as Gymnasium and PettingZoo environments (the `[rl]` extra).

`import sandbox.envs` registers the ids below with Gymnasium (once, however often it is
imported); then `gymnasium.make("cotransport/Lab-v0", config={...})`. `parallel_env(...)` is the
PettingZoo environment with agents `robot` and `person`. The README's environment section has
the spaces, the reward and the config keys.
"""

from __future__ import annotations

try:
    import gymnasium
    import pettingzoo  # noqa: F401
except ImportError as exc:  # pragma: no cover - the extra is in [dev]
    raise ImportError(
        f"sandbox.envs needs gymnasium and pettingzoo ({exc.name} is missing): "
        "pip install 'cotransport[rl]'"
    ) from None

from sandbox.envs.parallel import CotransportParallelEnv, parallel_env
from sandbox.envs.settings import EnvSettings, RewardConfig, parse_config
from sandbox.envs.single import CotransportEnv

__all__ = [
    "ENV_IDS",
    "CotransportEnv",
    "CotransportParallelEnv",
    "EnvSettings",
    "RewardConfig",
    "parallel_env",
    "parse_config",
    "register_envs",
]

# id -> (role, scene, defaults beyond the scene); a scene with several obstacles needs the
# paper profile of IC-MPC (the reference profile models one)
ENV_IDS: dict[str, tuple[str, dict[str, str]]] = {
    "cotransport/Lab-v0": ("robot", {"scene": "lab"}),
    "cotransport/LabPerson-v0": ("person", {"scene": "lab"}),
    "cotransport/TwoObstacles-v0": ("robot", {"scene": "two_obstacles"}),
    "cotransport/TwoObstaclesPerson-v0": (
        "person",
        {"scene": "two_obstacles", "robot": "icmpc:paper"},
    ),
    "cotransport/Corridor-v0": ("robot", {"scene": "corridor"}),
    "cotransport/CorridorPerson-v0": ("person", {"scene": "corridor"}),
}


def register_envs() -> None:
    """Register `ENV_IDS` with Gymnasium; ids already registered are left alone."""
    for env_id, (role, defaults) in ENV_IDS.items():
        if env_id in gymnasium.registry:
            continue
        gymnasium.register(
            id=env_id,
            entry_point="sandbox.envs.single:CotransportEnv",
            kwargs={"role": role, "defaults": defaults},
        )


register_envs()
