"""The environments with hand-written policies: run it as it is (`pip install -e ".[rl]"`).

    python examples/envs.py

1. The robot as the agent (`cotransport/Lab-v0`, a population person, the person behind the
   robot): a policy that steers round the obstacle's +x side to the goal, for a few episodes,
   then a random policy.
2. The person as the agent against IC-MPC (`cotransport/LabPerson-v0`): a scripted person who
   walks toward the goal, stepping round the obstacle on the left.

Each episode prints its outcome and cause, the return and a few of the study's metrics.
A learning library (e.g. stable-baselines3) takes the same ids; it is not needed here.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import gymnasium as gym  # noqa: E402

import sandbox.envs  # noqa: E402, F401  (registers the ids)
from scenes.loader import load_scene  # noqa: E402

LAB = load_scene("lab")
GOAL = LAB.goal  # m
OBSTACLE = LAB.obstacles[0].centre  # m
BESIDE = (OBSTACLE[0] + 0.7, OBSTACLE[1])  # m, a point to the obstacle's +x side


def round_the_box(obs: dict[str, np.ndarray]) -> np.ndarray:
    """Robot policy: (v m/s, omega rad/s) steering for a point beside the obstacle until the
    base is level with it, then for the goal."""
    x, y, th = obs["tf_map_robot"]
    tx, ty = BESIDE if y > OBSTACLE[1] else GOAL
    err = math.atan2(ty - y, tx - x) - th
    err = (err + math.pi) % (2.0 * math.pi) - math.pi
    return np.array([0.2 if abs(err) < 0.6 else 0.05, float(np.clip(1.5 * err, -1.0, 1.0))])


def person_left(obs: dict[str, np.ndarray]) -> np.ndarray:
    """Person policy: toward the goal, bending left of the obstacle while near it; the action
    is the velocity in units of person_max_speed."""
    hx, hy, _ = obs["tf_map_human"]
    dx, dy = GOAL[0] - hx, GOAL[1] - hy
    n = math.hypot(dx, dy) or 1.0
    ux, uy = dx / n, dy / n
    ox, oy = hx - OBSTACLE[0], hy - OBSTACLE[1]
    if math.hypot(ox, oy) < 1.2 and hy > OBSTACLE[1] - 0.3:
        ux, uy = ux + 1.0, uy  # the lab's left of the obstacle (walking -y) is its +x side
    n = math.hypot(ux, uy) or 1.0
    return 0.5 * np.array([ux / n, uy / n])  # 0.6 m/s of the 1.2 m/s limit


def episode(env: gym.Env, policy: Any, seed: int) -> None:
    """Run one episode and print how it ended."""
    obs, _ = env.reset(seed=seed)
    total, done, info = 0.0, False, {}
    while not done:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        total += reward
        done = terminated or truncated
    m = info["metrics"]
    print(
        f"  seed {seed}: {info['outcome']} at {info['t']:.1f} s ({info['cause']}); "
        f"return {total:+.2f}; stick path {m['path_stick_m']:.2f} m, side {m['side']}"
    )


def main() -> None:
    """The two parts of the module docstring."""
    env = gym.make("cotransport/Lab-v0", config={"max_time": 30.0, "start": "behind"})
    print("robot as the agent, steering round the box, population person:")
    for seed in range(3):
        episode(env, round_the_box, seed)
    print("robot as the agent, random actions:")
    env.action_space.seed(0)
    for seed in range(2):
        episode(env, lambda _obs: env.action_space.sample(), seed)
    env.close()
    env = gym.make("cotransport/LabPerson-v0", config={"max_time": 30.0, "start": "behind"})
    print("person as the agent (walking round the left) against IC-MPC:")
    for seed in range(2):
        episode(env, person_left, seed)
    env.close()


if __name__ == "__main__":
    main()
