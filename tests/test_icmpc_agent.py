"""IcmpcAgent and VanillaMpcAgent: §4 semantics, info, robustness, config, and lab trials."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from agents.config import ConfigError
from agents.geometry import stick_ends, stick_pose_scalar, tf_robot_obj
from agents.icmpc import reference
from agents.icmpc.controller import IcmpcAgent, VelocityEstimator
from agents.registry import UnknownNameError, make_agent
from agents.runner import EpisodeRunner
from agents.types import STOP, Observation, Outcome, RobotCommand
from scenes.loader import load_scene

LAB = load_scene("lab")
SIDE = LAB.start("side")
SIGMA = np.array([0.25, 1.0])
LO, HI = np.array([0.0, -1.0]), np.array([0.3, 1.0])


def hand_at(pose: tuple[float, float, float], yaw: float) -> tuple[float, float]:
    obj = stick_pose_scalar(pose, LAB.wrist_xy, yaw, LAB.stick_length)
    _, hand = stick_ends(np.array(obj), LAB.stick_length)
    return float(hand[0]), float(hand[1])


def obs_at(
    t: float,
    pose: tuple[float, float, float] = SIDE.tf_map_robot,
    v_robot: tuple[float, float] = (0.1, 0.2),
    v_human: tuple[float, float] = (-0.1, -0.5),
    yaw: float = SIDE.wrist_yaw,
) -> Observation:
    """The robot held at `pose`, the person at the stick's end walking at `v_human`."""
    hx, hy = hand_at(pose, yaw)
    return Observation(
        t, pose, v_robot, yaw, (hx + v_human[0] * t, hy + v_human[1] * t, -math.pi / 2), v_human
    )


def agent(spec: str = "icmpc", seed: int = 0, **settings: Any) -> Any:
    a = make_agent(spec, {spec.split(":")[0]: settings})
    a.reset(LAB, "side", np.random.default_rng(seed))
    return a


# -- the reference profile, one step by hand ------------------------------------------------------
def test_one_reference_step_matches_method_section_4() -> None:
    K, T, seed = 3, 4, 42
    a = agent("icmpc", seed, samples=K, horizon=T)
    check = np.random.default_rng(seed)
    U0 = check.standard_normal((1, T, 2))[0] * np.sqrt(SIGMA)
    assert np.allclose(a.mppi.U, U0)  # the initial plan is one draw from N(0, Sigma)
    a.act(obs_at(0.0))
    check.standard_normal((K, T, 2))  # the first tick's draw
    U_before = a.mppi.U.copy()
    obs = obs_at(2 / 15)  # two control ticks later: a finite difference over 0.133 s
    d = a.act(obs)
    v_h = np.array([-0.1, -0.5])
    assert np.allclose(d.info["v_human"], v_h)
    U = np.vstack([U_before[1:], obs.v_robot])  # shift, measured (v, omega) in the last slot
    V = np.clip(U + check.standard_normal((K, T, 2)) * np.sqrt(SIGMA), LO, HI)
    eps = V - U  # noise after clamping
    r = tf_robot_obj(np.array(LAB.wrist_xy), obs.wrist_yaw, LAB.stick_length)
    o, g = np.array(LAB.obstacles[0].centre), np.array(LAB.goal)
    s = np.tile(np.array(obs.tf_map_robot), (K, 1))
    S = (U[None] * eps / SIGMA).sum(axis=(1, 2))  # lambda = 1
    for t in range(T):
        s = reference.unicycle_step(s, V[:, t], 0.25)
        S += reference.running_cost(s, r, v_h, o, g)  # J_obs(base) + H(object), undiscounted
    S += reference.terminal_cost(s, g)
    w = np.exp(-(S - S.min()))
    w /= w.sum()
    U_new = U + np.einsum("k,ktm->tm", w, eps)
    assert np.allclose(d.info["plan_u"], U_new, rtol=0, atol=1e-9)
    assert math.isclose(d.command.v, U_new[0, 0], abs_tol=1e-9)
    assert math.isclose(d.command.omega, U_new[0, 1], abs_tol=1e-9)
    assert np.allclose(d.info["rollout_costs"], S, rtol=1e-9)


def test_velocity_is_a_finite_difference_over_at_least_a_tenth_of_a_second() -> None:
    est = VelocityEstimator(0.1)
    assert est.update(0.0, 1.0, 2.0) == (0.0, 0.0)
    assert est.update(1 / 15, 1.02, 2.0) == (0.0, 0.0)  # 0.067 s: too short, nothing yet
    vx, vy = est.update(2 / 15, 1.04, 2.0 - 0.1)
    assert math.isclose(vx, 0.04 * 7.5) and math.isclose(vy, -0.1 * 7.5)
    vx, _ = est.update(3 / 15, 1.10, 1.9)  # spans ticks 1..3
    assert math.isclose(vx, (1.10 - 1.02) * 7.5)
    assert est.update(3 / 15, 9.0, 9.0) == (vx, _)  # no new capture: the estimate holds


def test_velocity_uses_the_capture_time_of_the_pose() -> None:
    a = agent("icmpc")
    base = obs_at(0.0)
    a.act(base)
    moved = Observation(
        0.2,
        base.tf_map_robot,
        base.v_robot,
        base.wrist_yaw,
        (base.tf_map_human[0], base.tf_map_human[1] - 0.03, 0.0),
        (0.0, 0.0),
        mocap_age=0.05,
    )
    d = a.act(moved)
    assert np.allclose(d.info["v_human"], (0.0, -0.03 / 0.15))


def test_stop_rule_at_the_goal() -> None:
    a = agent("icmpc")
    at_goal = (LAB.goal[0] + 0.05, LAB.goal[1], -math.pi / 2)
    d = a.act(obs_at(0.0, pose=at_goal))
    assert d.command == STOP and d.info["stopped"]
    # the object centre within 0.25 m of the goal also stops (the base is 0.857 m away)
    obj = stick_pose_scalar(at_goal, LAB.wrist_xy, SIDE.wrist_yaw, LAB.stick_length)
    pose = (at_goal[0] + (LAB.goal[0] - obj[0]) * 0.9, at_goal[1], at_goal[2])
    d = a.act(obs_at(0.1, pose=pose))
    assert d.command == STOP and d.info["stopped"]


# -- info, profiles, Vanilla ----------------------------------------------------------------------
@pytest.mark.parametrize(
    "spec", ["icmpc", "icmpc:paper", "icmpc:carry", "vanilla", "vanilla:paper", "vanilla:carry"]
)
def test_info_has_the_documented_entries(spec: str) -> None:
    a = agent(spec, samples=50)
    for i in range(3):
        d = a.act(obs_at(i / 15))
    info = d.info
    T = a.config.horizon
    assert info["strategies"] == ("LEFT", "RIGHT")
    assert len(info["posterior"]) == 2 and math.isclose(sum(info["posterior"]), 1.0)
    assert 0.0 <= info["entropy_bits"] <= 1.0
    assert info["mode"] in ("LEFT", "RIGHT") and len(info["winding"]) == 1
    assert info["plan_xy"].shape == (T, 2) and info["plan_u"].shape == (T, 2)
    assert info["rollouts_xy"].shape == (30, T, 2) and info["rollout_costs"].shape == (30,)
    assert info["plan_frame"] == ("base" if ":" not in spec else "object")
    for key in ("cost_obs", "cost_ent", "cost_goal", "cost_perturbation", "plan_ms"):
        assert math.isfinite(info[key])
    terms = [v for k, v in info.items() if k.startswith("cost_") and k != "cost_total"]
    assert ("cost_bound" in info) == (":" in spec)  # the workspace: paper and carry
    assert math.isclose(info["cost_total"], sum(terms))
    assert np.all(np.isfinite(info["rollouts_xy"]))


def test_vanilla_has_no_entropy_term_and_icmpc_has_one() -> None:
    ic, va = agent("icmpc", 3), agent("vanilla", 3)
    for i in range(4):
        d_ic, d_va = ic.act(obs_at(i / 15)), va.act(obs_at(i / 15))
        assert d_va.info["cost_ent"] == 0.0
        assert d_va.info["entropy_bits"] == pytest.approx(d_ic.info["entropy_bits"])
    assert d_ic.info["cost_ent"] > 0.0  # behind the obstacle, both sides still possible
    assert va.config.w_ent == 0.0 and va.name == "vanilla"
    assert d_ic.command != d_va.command
    with pytest.raises(ConfigError, match="vanilla.w_ent"):
        make_agent("vanilla", {"vanilla": {"w_ent": "1"}})


@pytest.mark.parametrize("spec", ["icmpc", "icmpc:paper", "icmpc:carry"])
def test_same_seed_same_commands(spec: str) -> None:
    a, b, c = agent(spec, 5), agent(spec, 5), agent(spec, 6)
    run = [(a.act(o).command, b.act(o).command, c.act(o).command) for o in map(obs_at, (0, 0.1))]
    assert all(x == y for x, y, _ in run)
    assert any(x != z for x, _, z in run)


def test_profiles_and_overrides() -> None:
    a = make_agent("icmpc", {"icmpc": {"samples": "7", "horizon": "5", "w_goal": "2.5"}})
    assert isinstance(a, IcmpcAgent) and a.name == "icmpc"
    assert (a.config.samples, a.config.horizon, a.config.w_goal) == (7, 5, 2.5)
    assert a.config.discount == 1.0 and a.config.profile == "reference"
    p = make_agent("icmpc:paper", {})
    assert p.name == "icmpc:paper" and p.config.discount == 0.95
    q = make_agent("icmpc", {"icmpc": {"profile": "paper"}})
    assert q.config.profile == "paper" and q.config.discount == 0.95
    assert make_agent("vanilla:paper", {}).config.profile == "paper"
    with pytest.raises(ConfigError, match="icmpc.sample"):
        make_agent("icmpc", {"icmpc": {"sample": "7"}})
    with pytest.raises(ConfigError, match="samples"):
        make_agent("icmpc", {"icmpc": {"samples": "0"}})
    with pytest.raises(UnknownNameError, match="paper"):
        make_agent("icmpc:papr", {})


def test_the_carry_profile_and_its_vanilla() -> None:
    c, v = make_agent("icmpc:carry", {}), make_agent("vanilla:carry", {"vanilla": {"samples": 9}})
    assert c.name == "icmpc:carry" and v.name == "vanilla:carry"
    assert (c.config.samples, c.config.horizon, c.config.dt) == (1000, 30, 0.25)
    assert v.config.w_ent == 0.0 and v.config.samples == 9 and v.config.profile == "carry"
    with pytest.raises(UnknownNameError, match="icmpc:carry"):
        make_agent("icmpc:cary", {})


@pytest.mark.parametrize("spec", ["icmpc:paper", "icmpc:carry"])
def test_paper_and_carry_stop_once_the_stick_is_in_the_goal_region(spec: str) -> None:
    a = agent(spec, samples=20)
    gx, gy = LAB.goal
    # the person's end of the stick 0.2 m from the goal, its centre 0.66 m (the release's
    # rule would drive on): the arm and the stick point -x from a robot facing -y
    pose = (gx + 0.2 + 0.9144 + 0.30, gy - 0.0214, -math.pi / 2)
    _, (hx, hy) = stick_ends(np.array(stick_pose_scalar(pose, LAB.wrist_xy, 0.0, 0.9144)), 0.9144)
    assert math.hypot(hx - gx, hy - gy) == pytest.approx(0.2)
    assert a.act(obs_at(0.0, pose=pose, yaw=0.0)).command == STOP
    far = (pose[0] + 0.35, pose[1], pose[2])  # 0.55 m: outside the lab's 0.40 m goal region
    assert a.act(obs_at(0.1, pose=far, yaw=0.0)).command != STOP


def test_in_the_paper_profile_a_robot_that_stands_still_says_nothing() -> None:
    a = agent("icmpc:paper")
    still = a.act(obs_at(0.0, v_robot=(0.0, 0.0), v_human=(0.0, 0.0))).info
    b = agent("icmpc:paper")
    moving = b.act(
        obs_at(0.0, pose=(1.2572, 1.5786, -1.0), v_robot=(0.3, 0.0), v_human=(0.0, 0.0))
    ).info
    assert still["posterior"] == pytest.approx((0.5, 0.5))  # the reference: the heading counts
    assert moving["posterior"][0] > 0.6  # driving +x around the box's left: LEFT


def test_paper_profile_remembers_the_path() -> None:
    a = agent("icmpc:paper")
    pose = SIDE.tf_map_robot
    for i in range(40):  # the team slides +x around the obstacle: the stick passes it LEFT
        x = pose[0] + 0.02 * i
        y = pose[1] - 0.05 * i
        d = a.act(obs_at(i / 15, pose=(x, y, pose[2]), v_human=(0.3, -0.75)))
    assert d.info["winding"][0] < -0.25  # passed on the LEFT (w < 0)
    assert d.info["mode"] == "LEFT" and d.info["entropy_bits"] < 1e-9


# -- robustness -----------------------------------------------------------------------------------
class KinematicDriver:
    """The robot integrates its command; the person walks beside it. No physics."""

    tick_hz = 15.0

    def reset(self, scene: Any, start: str, rng: np.random.Generator) -> tuple[Observation, dict]:
        self.i, self.pose = 0, scene.start(start).tf_map_robot
        return self._obs(), self._info()

    def _obs(self) -> Observation:
        return obs_at(self.i / self.tick_hz, pose=self.pose)

    def _info(self, outcome: Outcome | None = None) -> dict[str, Any]:
        return {"truth": {}, "events": [], "outcome": outcome}

    def step(self, cmd: RobotCommand) -> tuple[Observation, dict]:
        x, y, th = self.pose
        dt = 1 / self.tick_hz
        self.pose = (
            x + cmd.v * math.cos(th) * dt,
            y + cmd.v * math.sin(th) * dt,
            th + cmd.omega * dt,
        )
        self.i += 1
        return self._obs(), self._info(Outcome("timeout", "", self.i / 15) if self.i >= 6 else None)

    def close(self) -> None:
        pass


def _run(a: Any) -> list[Any]:
    runner = EpisodeRunner(KinematicDriver(), a, LAB, "side", seed=1)
    runner.reset()
    ticks = []
    while not runner.done:
        ticks.append(runner.step())
    return ticks


@pytest.mark.parametrize("fault", ["nan", "raise"])
def test_a_failing_cost_stops_the_robot_with_an_event(fault: str) -> None:
    a = make_agent("icmpc", {})

    def broken(states: np.ndarray, V: np.ndarray) -> np.ndarray:
        if fault == "raise":
            raise FloatingPointError("cost blew up")
        return np.full(states.shape[:2], np.nan)

    original = IcmpcAgent.reset

    def reset(self: IcmpcAgent, scene: Any, start: str, rng: np.random.Generator) -> None:
        original(self, scene, start, rng)
        assert self.mppi is not None
        self.mppi.running_cost = broken

    a.reset = reset.__get__(a)  # type: ignore[method-assign]
    ticks = _run(a)
    assert all(t.robot_cmd == STOP for t in ticks)
    kinds = [e.kind for t in ticks for e in t.events]
    assert kinds.count("agent_error") == len(ticks) - 1  # every planning tick, none silent
    cause = next(e.cause for t in ticks for e in t.events if e.kind == "agent_error")
    assert ("non-finite" in cause) if fault == "nan" else ("cost blew up" in cause)


@pytest.mark.parametrize("spec", ["icmpc", "icmpc:paper"])
def test_a_nan_observation_is_refused_and_forgotten(spec: str) -> None:
    a = agent(spec)
    a.act(obs_at(0.0))
    bad = obs_at(1 / 15, pose=(math.nan, 1.0, 0.0))
    with pytest.raises(ValueError, match="non-finite observation"):
        a.act(bad)
    d = a.act(obs_at(2 / 15))  # mocap is back: the winding and the velocity are intact
    assert all(math.isfinite(w) for w in d.info["winding"])
    assert np.allclose(d.info["v_human"], (-0.1, -0.5))


def test_the_reference_profile_refuses_several_obstacles() -> None:
    with pytest.raises(ConfigError, match="icmpc:paper"):
        make_agent("icmpc", {}).reset(load_scene("two_obstacles"), "side", np.random.default_rng(0))


def test_some_nan_costs_are_dropped_and_counted() -> None:
    a = agent("icmpc", samples=20)
    assert a.mppi is not None
    good = a.mppi.running_cost

    def half_nan(states: np.ndarray, V: np.ndarray) -> np.ndarray:
        c = np.array(good(states, V))
        c[:10] = np.nan
        return c

    a.mppi.running_cost = half_nan
    d = a.act(obs_at(0.0))
    assert d.info["nonfinite_costs"] == 10
    assert math.isfinite(d.command.v) and math.isfinite(d.command.omega)


@settings(max_examples=25, deadline=None)
@given(
    x=st.floats(-0.8, 1.9),
    y=st.floats(-2.8, 2.7),
    th=st.floats(-math.pi, math.pi),
    yaw=st.floats(-1.4, 4.4),
    v=st.floats(-0.5, 0.5),
    w=st.floats(-2, 2),
    hvx=st.floats(-1, 1),
    hvy=st.floats(-1, 1),
    spec=st.sampled_from(["icmpc", "icmpc:paper", "icmpc:carry"]),
)
def test_commands_always_within_bounds(
    x: float,
    y: float,
    th: float,
    yaw: float,
    v: float,
    w: float,
    hvx: float,
    hvy: float,
    spec: str,
) -> None:
    a = agent(spec, samples=20)
    for i in range(3):
        d = a.act(obs_at(i / 15, pose=(x, y, th), v_robot=(v, w), v_human=(hvx, hvy), yaw=yaw))
        assert 0.0 <= d.command.v <= 0.3 and -1.0 <= d.command.omega <= 1.0


# -- the lab, with the simulated world ------------------------------------------------------------
TRIALS = [(s, side) for s in ("side", "behind", "front") for side in ("left", "right")]
KNOWN = {  # the released controller with this person on the real Stretch; see the report
    ("side", "right"): "the reference profile's rollouts move a lone base and its costs look "
    "only at the base: from the side start the stick straddles the box while the base's path "
    "is clear, so the robot drives on and the stick hits the box, however the person holds "
    "their end (a person on the keyboard fails the same way); icmpc:carry passes there",
    ("behind", "right"): "in single file the stick trails straight back from the wrist, "
    "inside the 18 deg the wrist cannot reach (stretch_body: 342 deg between the stops, at any "
    "calibration), so behind the robot it sits at the 256.5 deg stop, rigid with the base: the "
    "robot's right turn swings the person's end toward +x and their velocity, which the "
    "released inference reads, says LEFT; the team passes on the LEFT. A person who pulls to "
    "their right instead turns the robot to its left (a jackknife). With no stops the same "
    "people pass RIGHT, with the wrist at up to 331 deg",
}
DECIDED_BITS = 0.1  # entropy after the stick has passed the obstacle, bits


@pytest.mark.parametrize(
    ("start", "side"),
    [
        pytest.param(s, side, marks=pytest.mark.xfail(reason=KNOWN[(s, side)], strict=True))
        if (s, side) in KNOWN
        else (s, side)
        for s, side in TRIALS
    ],
)
def test_icmpc_and_a_committed_person_reach_the_goal(start: str, side: str) -> None:
    assert_reaches_the_goal_on_the_side(start, side)


def test_without_the_wrist_stops_the_person_behind_leads_the_robot_right() -> None:
    # the known behind/right case (with the stops the team passes LEFT at every seed), with a
    # wrist that has no yaw stops: the person set on the right now gets their side, though not
    # every time (the free stick also lets the robot's turn swing them left, or into the box)
    lab = load_scene("lab")
    free = dataclasses.replace(lab, wrist_yaw_limits=(-math.pi, 2.0 * math.pi))
    right = 0
    for seed in range(4):
        outcome, entropy = committed_lab_trial("behind", "right", free, seed)
        w = entropy[-1, 2] if len(entropy) else 0.0
        right += outcome is not None and outcome.kind == "goal" and w >= 0.25
    assert right >= 2, right


def committed_lab_trial(
    start: str, side: str, scene: Any = None, seed: int = 0
) -> tuple[Any, np.ndarray]:
    """IC-MPC (reference) with `committed:side` from `start`, 40 s at most: the outcome and,
    per plan, (t s, entropy bits, winding of the stick centre) `(n, 3)`."""
    pytest.importorskip("pymunk")
    from agents.spec import TrialSpec
    from sandbox.trial import build_trial

    spec = TrialSpec(
        robot="icmpc", human=f"committed:{side}", start=start, out=None, max_time=40.0, seed=seed
    )
    run = build_trial(spec, scene=scene)
    run.reset()
    entropy: list[tuple[float, float, float]] = []
    while not run.done:
        tick = run.step()
        if tick.decided and "entropy_bits" in tick.info:
            entropy.append((tick.t, tick.info["entropy_bits"], tick.info["winding"][0]))
    return run.outcome, np.array(entropy).reshape(-1, 3)


def assert_reaches_the_goal_on_the_side(start: str, side: str, scene: Any = None) -> None:
    """IC-MPC (reference) with `committed:side` from `start` ends at the goal, the stick past
    the obstacle on the person's side and the belief settled after it."""
    outcome, entropy = committed_lab_trial(start, side, scene)
    assert outcome is not None and outcome.kind == "goal", outcome
    t, h, w = entropy.T
    # the person's side: LEFT is w < 0 (the stick centre round the +x side), RIGHT w > 0
    assert np.sign(w[-1]) == (-1.0 if side == "left" else 1.0) and abs(w[-1]) >= 0.25, w[-1]
    after = np.abs(w) >= 0.25  # the stick has passed the obstacle
    assert after.any() and h[after].max() < DECIDED_BITS, h[after].max()
