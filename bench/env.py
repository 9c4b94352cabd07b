"""How fast the environments step (the `[rl]` extra).

    python bench/env.py                 # 3 runs of each figure
    python bench/env.py --runs 5 --steps 3000

Prints, as medians over the runs:
  * robot-as-agent (`cotransport/Lab-v0`, a population person, no rendering, no recording, one
    process): environment steps per second with random actions, and, with the robot standing
    still, the ticks per second against `rollout`'s with the `stop` robot and the same people
    in the same run: the wrapper's overhead;
  * person-as-agent with IC-MPC (`cotransport/LabPerson-v0`): steps per second (bounded by the
    planner);
  * `AsyncVectorEnv` with 2 workers against 1 environment (steps of all environments per
    second).
Actions are drawn from the action space up front, so drawing them is not timed. Wall-clock
medians (with the CPU time per step of the single-process figures, steadier on a busy machine).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import gymnasium as gym  # noqa: E402

import sandbox.envs  # noqa: E402, F401
from agents.spec import TrialSpec  # noqa: E402
from sandbox.trial import build_trial  # noqa: E402

CONFIG = {"human": "population", "metrics": False}


def env_rate(
    env_id: str, config: dict, steps: int, seed: int, still: bool = False
) -> tuple[float, float, int]:
    """(steps/s wall, CPU us per step, ticks per step) of `steps` steps, resets included, with
    random actions (`still`: the robot standing still, as the stop robot of `rollout`)."""
    env = gym.make(env_id, config=config)
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(256)]
    if still:
        actions = [np.zeros(2)]
    env.reset(seed=seed)
    w0, c0 = time.perf_counter(), time.process_time()
    for k in range(steps):
        *_, terminated, truncated, _ = env.step(actions[k % len(actions)])
        if terminated or truncated:
            env.reset()
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    per = env.unwrapped.front.episode.ticks_per_step
    env.close()
    return steps / wall, 1e6 * cpu / steps, per


def rollout_rate(ticks: int, seed: int) -> float:
    """Ticks/s of `rollout` (stop robot, population person) over at least `ticks` ticks."""
    done, wall, k = 0, 0.0, 0
    while done < ticks:
        spec = TrialSpec(robot="stop", human="population", seed=seed + k, out=None)
        runner = build_trial(spec)
        w0 = time.perf_counter()
        result = runner.run()
        wall += time.perf_counter() - w0
        done, k = done + result.ticks, k + 1
    return done / wall


def vector_rate(n_envs: int, steps: int, seed: int) -> float:
    """Steps/s of all environments of an AsyncVectorEnv of `n_envs` (one worker each)."""
    fns = [lambda: gym.make("cotransport/Lab-v0", config=CONFIG) for _ in range(n_envs)]
    vec = gym.vector.AsyncVectorEnv(fns)
    vec.action_space.seed(seed)
    actions = [vec.action_space.sample() for _ in range(64)]
    vec.reset(seed=seed)
    w0 = time.perf_counter()
    for k in range(steps):
        vec.step(actions[k % len(actions)])
    wall = time.perf_counter() - w0
    vec.close()
    return n_envs * steps / wall


def main(argv: list[str] | None = None) -> int:
    """Print the figures; returns the exit code."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--runs", type=int, default=3)
    p.add_argument("--steps", type=int, default=2000, help="robot-as-agent steps per run")
    args = p.parse_args(argv)
    robot, cpu, ratio, person, single, vec2 = [], [], [], [], [], []
    for r in range(args.runs):
        rate, us, per = env_rate("cotransport/Lab-v0", CONFIG, args.steps, 100 + r)
        still, _, _ = env_rate("cotransport/Lab-v0", CONFIG, args.steps, 100 + r, still=True)
        ticks = rollout_rate(args.steps * per, 100 + r)
        robot.append(rate)
        cpu.append(us)
        ratio.append(ticks / (still * per))
        person.append(env_rate("cotransport/LabPerson-v0", {"metrics": False}, 150, r)[0])
        single.append(vector_rate(1, args.steps // 4, r))
        vec2.append(vector_rate(2, args.steps // 4, r))
    med = statistics.median
    print(f"robot-as-agent (Lab-v0, population person), {args.runs} runs of {args.steps} steps:")
    print(f"  {med(robot):7.0f} steps/s ({med(cpu):.0f} us CPU per step of {per} ticks)")
    print(
        f"  rollout's ticks/s / the env's, both with the robot standing still: {med(ratio):.2f}x "
        "(the wrapper's overhead)"
    )
    print(f"person-as-agent (LabPerson-v0, icmpc): {med(person):7.0f} steps/s")
    print(
        f"AsyncVectorEnv: 1 env {med(single):.0f} steps/s, 2 workers {med(vec2):.0f} steps/s "
        f"({med(vec2) / med(single):.2f}x)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
