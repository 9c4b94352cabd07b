"""Planning time of IC-MPC and Vanilla-MPC against the plain vectorised numpy MPPI step.

    python bench/plan.py                       # K = 100, 1000, 10000; 200 calls each
    python bench/plan.py --samples 100 --calls 500
    python bench/plan.py --samples --lab-seeds 5   # only the lab trials, seeds 0..4
    python bench/plan.py --samples --lab-scene my_lab.toml   # the same trials in another scene
    python bench/plan.py --samples --lab-seeds 0 --vrnn-checkpoint PATH   # only the VRNN
    python bench/plan.py --samples 1000 --lab-seeds 10 --lab-robots icmpc,icmpc:paper,icmpc:carry

For each K it times `agent.act(obs)` (the whole tick: velocity estimate, stick pose, belief,
MPPI, the chosen plan's cost terms and the info for the HUD) for `icmpc` (reference profile),
`icmpc:paper`, `vanilla`, `vanilla:paper`, `icmpc:carry` and `vanilla:carry` (the carry
profile plans over its own horizon, T = 30), and, interleaved call by call in the same loop,
the floor tool's numpy MPPI step (`../shared/tools/numpy_mppi_floor.py`, its `icmpc` and
`vanilla` variants) at K = 100 and 1000. It prints medians, 90th percentiles and the ratio of
each median to the floor's icmpc median. Figures on a loaded machine are noisy; interleaving
keeps the ratios fair.

Then it runs the lab trials of IC-MPC (reference profile; `--lab-robots` names others, one
table each) with a committed person, from each of the three starts and for each side, for
`--lab-seeds` seeds (0 skips them), and prints each
trial's outcome, the side the stick passed (winding number of its centre, |w| >= 1/4), the
most entropy after it passed and how near the stick came to the goal centre (the goal's radius
is the scene's, 0.40 m in the lab). A trial counts when it ends at the goal, on the person's side,
with that entropy below 0.1 bit.
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import os
import statistics
import sys
import time
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from agents.geometry import stick_ends, stick_pose_scalar  # noqa: E402
from agents.registry import make_agent  # noqa: E402
from agents.types import Observation  # noqa: E402
from scenes.loader import load_scene  # noqa: E402

FLOOR = Path(__file__).resolve().parents[2] / "shared" / "tools" / "numpy_mppi_floor.py"
ROBOTS = ("icmpc", "icmpc:paper", "vanilla", "vanilla:paper", "icmpc:carry", "vanilla:carry")
FLOOR_MAX_K = 1000
STATE0 = (1.0, 1.5, -math.pi / 2)  # the floor tool's robot pose
HUMAN_VEL = (-0.05, -0.40)  # and person's velocity, m/s
LAB_TRIALS = [(s, side) for s in ("side", "behind", "front") for side in ("left", "right")]
DECIDED_BITS = 0.1  # entropy after the stick has passed the obstacle, bits
VRNN_CHECKPOINT = Path(__file__).resolve().parents[2] / "shared" / "data" / "vrnn" / "model.ckpt"


def load_floor(path: Path) -> ModuleType | None:
    """The floor tool as a module, or None when the file is not there."""
    if not path.is_file():
        return None
    spec = importlib.util.spec_from_file_location("numpy_mppi_floor", path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


class AgentCase:
    """An agent fed a person walking at HUMAN_VEL beside a robot held at STATE0."""

    def __init__(self, spec: str, K: int) -> None:
        self.scene = load_scene("lab")
        self.agent = make_agent(spec, {spec.split(":")[0]: {"samples": K}})
        self.agent.reset(self.scene, "side", np.random.default_rng(0))
        obj = stick_pose_scalar(STATE0, self.scene.wrist_xy, 0.0, self.scene.stick_length)
        _, hand = stick_ends(np.array(obj), self.scene.stick_length)
        self.hand = (float(hand[0]), float(hand[1]))
        self.i = 0

    def __call__(self) -> Any:
        t = self.i / 15.0
        self.i += 1
        hx, hy = self.hand[0] + HUMAN_VEL[0] * t, self.hand[1] + HUMAN_VEL[1] * t
        obs = Observation(t, STATE0, (0.2, 0.0), 0.0, (hx, hy, -math.pi / 2), HUMAN_VEL)
        return self.agent.act(obs)


class FloorCase:
    """One `mppi_step` of the floor tool, warm-started like its own benchmark."""

    def __init__(self, floor: ModuleType, K: int, with_entropy: bool) -> None:
        self.floor, self.K, self.ent = floor, K, with_entropy
        self.rng = np.random.default_rng(0)
        self.U = self.rng.standard_normal((floor.T_DEFAULT, 2)) * np.sqrt(floor.SIG)
        self.h_idx = floor.human_bin(np.array(HUMAN_VEL))

    def __call__(self) -> Any:
        self.U = self.floor.mppi_step(self.U, self.rng, self.K, self.ent, self.h_idx)
        return self.U


class VrnnCase:
    """The VRNN robot in the lab, the team walking 0.2 m/s in -y (a moving history)."""

    def __init__(self, checkpoint: Path, dtype: str) -> None:
        self.scene = load_scene("lab")
        ov = {"vrnn": {"checkpoint": str(checkpoint), "dtype": dtype}}
        self.agent: Any = make_agent("vrnn", ov)
        self.agent.reset(self.scene, "side", np.random.default_rng(0))
        self.i = 0
        for _ in range(31):
            self.plan()

    def obs(self) -> Observation:
        t = (self.i % 60) / 15.0  # 4 s of walking, then from the start again
        self.i += 1
        x, y, th = STATE0
        robot = (x, y - 0.2 * t, th)
        return Observation(t, robot, (0.2, 0.0), 0.0, (x - 0.9, y - 0.2 * t, th), (0.0, -0.2))

    def predict(self) -> Any:
        return self.agent.predict()

    def plan(self) -> Any:
        return self.agent.act(self.obs())


def vrnn(checkpoint: Path, calls: int, warmup: int) -> None:
    """Median and p90 ms of one VRNN prediction and one whole VRNN plan, float64 and float32."""
    if not checkpoint.is_file():
        print(f"VRNN: no checkpoint at {checkpoint} (see --vrnn-checkpoint): not timed")
        return
    cases: dict[str, Any] = {}
    for dtype in ("float64", "float32"):
        case = VrnnCase(checkpoint, dtype)
        cases[f"{dtype} predict"] = case.predict
        cases[f"{dtype} plan"] = case.plan
    ms = measure(cases, calls, min(warmup, calls))
    print(
        f"VRNN (lab, K=100, T=15, 16 x 120 sampled steps), {calls} interleaved calls, "
        "median / p90 ms"
    )
    for name, xs in ms.items():
        print(f"  {name:16s} {statistics.median(xs):9.3f} {p90(xs):9.3f}")


def measure(cases: dict[str, Any], calls: int, warmup: int) -> dict[str, list[float]]:
    """Interleaved timings, ms: each call runs every case once, in turn."""
    for _ in range(warmup):
        for fn in cases.values():
            fn()
    out: dict[str, list[float]] = {name: [] for name in cases}
    for _ in range(calls):
        for name, fn in cases.items():
            t0 = time.perf_counter()
            fn()
            out[name].append(1e3 * (time.perf_counter() - t0))
    return out


def p90(xs: list[float]) -> float:
    s = sorted(xs)
    return s[min(len(s) - 1, math.ceil(0.9 * len(s)) - 1)]


def lab_trial(
    start: str, side: str, seed: int, scene: str = "lab", robot: str = "icmpc"
) -> tuple[str, str, float, float, bool]:
    """One lab trial: (outcome, side passed, most entropy after passing, how near the stick
    came to the goal centre in m, whether it counts)."""
    from agents.geometry import segment_distance
    from agents.spec import TrialSpec
    from sandbox.trial import build_trial

    spec = TrialSpec(
        scene=scene,
        robot=robot,
        human=f"committed:{side}",
        start=start,
        out=None,
        max_time=40.0,
        seed=seed,
    )
    run = build_trial(spec)
    run.reset()
    w, h, near = 0.0, 0.0, math.inf
    gx, gy = run.scene.goal
    while not run.done:
        tick = run.step()
        ends = tick.truth.get("stick_ends")
        if ends is not None:
            near = min(near, segment_distance(*ends, gx, gy))
        if tick.decided and "winding" in tick.info:
            w = float(tick.info["winding"][0])
            if abs(w) >= 0.25:
                h = max(h, float(tick.info["entropy_bits"]))
    passed = "left" if w <= -0.25 else "right" if w >= 0.25 else "-"
    kind = run.outcome.kind if run.outcome is not None else "-"
    return kind, passed, h, near, kind == "goal" and passed == side and h < DECIDED_BITS


def lab(seeds: int, scene: str = "lab", robot: str = "icmpc") -> None:
    name = "icmpc (reference)" if robot == "icmpc" else robot
    print(
        f"{scene}: {name} with committed:SIDE, 40 s, seeds 0..{seeds - 1}: "
        "outcome / side passed / most bits after passing / nearest stick to goal, m"
    )
    ok = [0] * seeds
    for start, side in LAB_TRIALS:
        cells = []
        for seed in range(seeds):
            kind, passed, h, near, good = lab_trial(start, side, seed, scene, robot)
            ok[seed] += good
            cells.append(f"{kind:>9s} {passed:>5s} {h:4.2f} {near:4.2f}{'' if good else ' *'}")
        print(f"  {start:6s} {side:5s} " + " | ".join(cells))
    print("  trials that count, per seed: " + ", ".join(f"{n}/{len(LAB_TRIALS)}" for n in ok))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, nargs="*", default=[100, 1000, 10000])
    ap.add_argument("--calls", type=int, default=200)
    ap.add_argument("--warmup", type=int, default=20)
    ap.add_argument("--floor", type=Path, default=FLOOR, help="path of numpy_mppi_floor.py")
    ap.add_argument("--lab-seeds", type=int, default=3, help="seeds of the lab trials (0: none)")
    ap.add_argument("--lab-scene", default="lab", help="scene of the lab trials (name or .toml)")
    ap.add_argument("--vrnn-calls", type=int, default=60, help="VRNN calls per case (0: none)")
    ap.add_argument("--vrnn-checkpoint", type=Path, help="the authors' VRNN model.ckpt")
    ap.add_argument("--lab-robots", default="icmpc", help="controllers of the lab trials, a,b,c")
    a = ap.parse_args(argv)
    floor = load_floor(a.floor)
    print(f"numpy {np.__version__}, T=15, {a.calls} interleaved calls per case, median / p90 ms")
    if floor is None:
        print(f"floor tool not found at {a.floor}: no ratios")
    for K in a.samples:
        calls = a.calls if K <= 1000 else max(20, a.calls // 10)
        cases: dict[str, Any] = {r: AgentCase(r, K) for r in ROBOTS}
        if floor is not None and K <= FLOOR_MAX_K:
            cases["floor-icmpc"] = FloorCase(floor, K, True)
            cases["floor-vanilla"] = FloorCase(floor, K, False)
        ms = measure(cases, calls, min(a.warmup, calls))
        ref = statistics.median(ms["floor-icmpc"]) if "floor-icmpc" in ms else None
        print(f"K={K}")
        for name, xs in ms.items():
            med = statistics.median(xs)
            ratio = f"  {med / ref:5.2f} x floor-icmpc" if ref else ""
            print(f"  {name:14s} {med:9.3f} {p90(xs):9.3f}{ratio}")
    if a.vrnn_calls > 0:
        env = os.environ.get("COTRANSPORT_VRNN_CHECKPOINT")
        vrnn(a.vrnn_checkpoint or Path(env or VRNN_CHECKPOINT), a.vrnn_calls, a.warmup)
    if a.lab_seeds > 0:
        for robot in a.lab_robots.split(","):
            lab(a.lab_seeds, a.lab_scene, robot.strip())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
