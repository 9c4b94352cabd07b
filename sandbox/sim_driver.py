"""SimDriver: the simulator behind the `Driver` protocol (a `World` plus a `HumanInput`).

Each `step(cmd)` is one tick: the person reads the latest observation and answers with a walking
velocity, then the world advances `physics_hz / tick_hz` fixed physics steps. The observation is
what the Stretch and a motion-capture rig would report: the base pose and the person's pose and
velocity from motion capture (every tick, optional Gaussian noise), the base odometry sampled at
`odom_hz` and held between samples (with its age), and the wrist yaw from its encoder. The
odometry is the base's true forward speed and yaw rate, which is what the wheel encoders read
while the wheels roll without slip. Times come from the tick counter only.

The person's tracked pose is their helmet, as in the study: a simulated person with a `head`
(`agents.humans.gait.HeadMotion`) has the helmet placed over their body each tick from the
body's true position and velocity, and the observation's `tf_map_human` and `v_map_human` are
the helmet's (what the robot and the recording see); without a head they are the body's. The
person themself reads the same observation with their own body's true pose and velocity in
those fields (one knows where one's hands are), so the head's steps and sway never steer them.
The body the stick pulls on is the world's person disc either way.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from agents.config import to_dict
from agents.protocols import HumanInput
from agents.types import Event, HumanCommand, Observation, RobotCommand
from sandbox.world import World, WorldConfig
from scenes.model import Scene


class SimDriver:
    """The pymunk world as a `Driver`; build one per session, `reset` it per trial.

    Args:
        human: who walks the person's end (a simulated person, keyboard, replay, ...).
        config: the world's parameters (default `WorldConfig()`).
    """

    def __init__(self, human: HumanInput, config: WorldConfig | None = None) -> None:
        self.human = human
        self.config = config or WorldConfig()
        self.tick_hz = self.config.tick_hz
        self.world: World | None = None
        self.head = getattr(human, "head", None)  # HeadMotion or None: the helmet marker
        self._obs: Observation | None = None
        self._own: Observation | None = None  # what the person reads (their body's pose)
        self._noise_rng: np.random.Generator | None = None
        self._noisy = False
        self._odom = (0.0, 0.0)
        self._odom_t = 0.0
        self._odom_k = 0

    def reset(
        self, scene: Scene, start: str, rng: np.random.Generator
    ) -> tuple[Observation, dict[str, Any]]:
        """Build a fresh world for `scene` at `start`; the person gets their own generator.

        `rng` is split with `spawn` into generators for the world (start jitter), the person
        and the sensor noise, so adding noise never changes what the person does.
        """
        world_rng, human_rng, noise_rng = rng.spawn(3)
        cfg = self.config
        self.world = World(scene, start, cfg, world_rng)
        self.human.reset(scene, start, human_rng)
        self.head = getattr(self.human, "head", None)
        if self.head is not None:
            self.head.reset()
        self._noise_rng = noise_rng
        self._noisy = any(
            s > 0.0
            for s in (
                cfg.mocap_noise_xy,
                cfg.mocap_noise_theta,
                cfg.mocap_noise_v,
                cfg.odom_noise_v,
                cfg.odom_noise_omega,
            )
        )
        self._odom_k = 0
        self._obs, self._own = self._observe()
        info: dict[str, Any] = {
            "truth": self.world.truth(),
            "events": [],
            "outcome": None,
            "human_cmd": HumanCommand(),
            # the helmet's settings, as drawn at the person's reset (recorded in meta.json)
            "human_head": None if self.head is None else to_dict(self.head.config),
        }
        return self._obs, info

    def step(self, cmd: RobotCommand) -> tuple[Observation, dict[str, Any]]:
        """One tick with robot command `cmd`; returns the next observation and the info dict."""
        world, obs, own = self.world, self._obs, self._own
        if world is None or obs is None or own is None:
            raise RuntimeError("SimDriver.step() before reset()")
        events: list[Event] = []
        v, omega = cmd.v, cmd.omega
        if not (math.isfinite(v) and math.isfinite(omega)):
            events.append(Event(obs.t, "robot_cmd_nan", f"non-finite robot command {cmd}"))
            v = omega = 0.0
        human_cmd = self.human.read(own)
        hx, hy = human_cmd.vx, human_cmd.vy
        if not (math.isfinite(hx) and math.isfinite(hy)):
            events.append(Event(obs.t, "human_cmd_nan", f"non-finite person command {human_cmd}"))
            hx = hy = 0.0
        world.step(v, omega, hx, hy)
        if world.has_events:
            events.extend(world.drain_events())
        self._obs, self._own = self._observe()
        info: dict[str, Any] = {
            "truth": world.truth(),
            "events": events,
            "outcome": world.outcome,
            "human_cmd": human_cmd,
        }
        return self._obs, info

    def close(self) -> None:
        """Free the world."""
        self.world = None

    def _observe(self) -> tuple[Observation, Observation]:
        """(what motion capture and the robot's sensors report, what the person reads)."""
        w = self.world
        assert w is not None
        cfg, n, t = self.config, w.ticks, w.t
        th = w.robot_th
        if n * cfg.odom_hz >= self._odom_k * cfg.tick_hz - 1e-9:  # an odometry sample is due
            vx, vy = w.robot_v
            self._odom = (vx * math.cos(th) + vy * math.sin(th), w.robot_omega)
            self._odom_t = t
            self._odom_k = int(n * cfg.odom_hz / cfg.tick_hz + 1e-9) + 1
            if self._noisy:
                assert self._noise_rng is not None
                e = self._noise_rng.standard_normal(2)
                self._odom = (
                    self._odom[0] + cfg.odom_noise_v * float(e[0]),
                    self._odom[1] + cfg.odom_noise_omega * float(e[1]),
                )
        rth = (th + math.pi) % (2.0 * math.pi) - math.pi
        (rx, ry), (bx, by), bv, pth = w.robot_xy, w.person_xy, w.person_v, w.heading
        px, py, hv = bx, by, bv
        if self.head is not None:
            px, py, hvx, hvy = self.head.update(t, bx, by, bv[0], bv[1])
            hv = (hvx, hvy)
        age = t - self._odom_t
        if not self._noisy:
            robot = (rx, ry, rth)
            yaw = w.stick_th - th  # the wrist yaw
            obs = Observation(t, robot, self._odom, yaw, (px, py, pth), hv, age, 0.0)
            if self.head is None:
                return obs, obs
            return obs, Observation(t, robot, self._odom, yaw, (bx, by, pth), bv, age, 0.0)
        assert self._noise_rng is not None
        e = self._noise_rng.standard_normal(8).tolist()
        sxy, sth, sv = cfg.mocap_noise_xy, cfg.mocap_noise_theta, cfg.mocap_noise_v
        rx, ry, rth = rx + sxy * e[0], ry + sxy * e[1], _wrap(rth + sth * e[2])
        px, py, pth = px + sxy * e[3], py + sxy * e[4], _wrap(pth + sth * e[5])
        hv = (hv[0] + sv * e[6], hv[1] + sv * e[7])
        robot = (rx, ry, rth)
        obs = Observation(t, robot, self._odom, w.wrist_yaw, (px, py, pth), hv, age, 0.0)
        own = Observation(t, robot, self._odom, w.wrist_yaw, (bx, by, w.heading), bv, age, 0.0)
        return obs, own


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi
