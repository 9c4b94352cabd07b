"""Wire one robot trial: the Stretch (or the fake lab), motion capture, the agent, the safety
layer and the recorder, around the same `EpisodeRunner` as the simulator (tick = control =
15 Hz). `main.py robot` and the tests build trials here.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from agents.config import ConfigError
from agents.recording import RunRecorder
from agents.registry import make_agent, make_human, section_config
from agents.runner import EpisodeRunner, LoopConfig
from agents.safety import SafetyConfig, SafetyLayer
from agents.spec import TrialSpec, runner_for
from agents.stretch.body_import import import_robot_class
from agents.stretch.clock import VirtualClock
from agents.stretch.driver import StretchDriver
from agents.stretch.fake import FakeLab, RehearsalDriver
from agents.stretch.faults import LASTING, FaultSchedule, FaultyAgent
from agents.stretch.sources import open_source
from scenes.loader import load_scene

if TYPE_CHECKING:
    from scenes.model import Scene


@dataclass
class RobotSession:
    """What `build_robot_session` made: run `runner.run(on_tick)`."""

    spec: TrialSpec
    runner: EpisodeRunner
    safety: SafetyLayer
    driver: StretchDriver
    lab: FakeLab | None
    recorder: RunRecorder | None


ROBOT_DRIVERS = ("stretch", "fake")


def build_robot_session(spec: TrialSpec, *, scene: Scene | None = None) -> RobotSession:
    """Build the trial of `spec` on the real robot (`driver = "stretch"`) or the fake robot and
    lab (`"fake"`, whose simulated person is `spec.human`); `scene` is the scene ready-made (a
    re-simulation's recorded one) instead of `spec.scene`. Bad input raises ConfigError (or a
    registry/scene error), and for the real robot a stretch_body that cannot be imported here
    raises StretchError."""
    if spec.driver not in ROBOT_DRIVERS:
        expected = ", ".join(ROBOT_DRIVERS)
        raise ConfigError(f"--driver {spec.driver!r}: expected one of {expected} on a robot")
    scene = scene or load_scene(spec.scene)
    try:
        scene.start(spec.start)
    except KeyError as exc:
        raise ConfigError(str(exc.args[0])) from None
    ov = spec.overrides
    stretch_cfg = section_config("stretch", ov)
    mocap_cfg = section_config("mocap", ov)
    safety_cfg = section_config("safety", ov, SafetyConfig(overrun="enforce"))
    if not safety_cfg.enabled:
        raise ConfigError("safety.enabled: the safety layer cannot be turned off on the robot")
    if "control_hz" in spec.section("loop"):
        raise ConfigError("loop.control_hz: on the robot control runs at stretch.tick_hz")
    loop = section_config("loop", ov, LoopConfig(stretch_cfg.tick_hz, spec.max_time))
    faults = FaultSchedule.parse(spec.inject)
    agent: Any = make_agent(spec.robot, ov)
    if faults.faults:
        agent = FaultyAgent(agent, faults)
    lab, person = None, None
    if spec.driver == "fake":
        if spec.mocap:
            raise ConfigError("--mocap: the fake driver streams its own motion capture")
        clock = VirtualClock(speed=spec.speed)
        person = make_human(spec.human, ov)
        lab = FakeLab(
            scene,
            spec.start,
            person,
            seed=spec.seed,
            faults=faults,
            clock=clock,
            mocap_config=mocap_cfg,
        )
        driver: StretchDriver = RehearsalDriver(lab, stretch_cfg, dry_run=spec.dry_run)
    else:
        lasting = sorted({f.kind for f in faults.faults if f.kind in LASTING})
        if lasting:
            raise ConfigError(f"--inject {lasting[0]}: needs --driver fake")
        if not spec.mocap:
            raise ConfigError("--mocap: expected natnet://SERVER for the real robot")
        source = open_source(spec.mocap, mocap_cfg)
        import_robot_class()  # not installed or not configured: one line before anything starts
        driver = StretchDriver(source, stretch_cfg, mocap_config=mocap_cfg, dry_run=spec.dry_run)
    configs = {"stretch": stretch_cfg, "mocap": mocap_cfg, "safety": safety_cfg, "loop": loop}
    safety = SafetyLayer(safety_cfg)
    runner = runner_for(spec, scene, driver, agent, person, configs, safety)
    recorder = runner.recorder if isinstance(runner.recorder, RunRecorder) else None
    return RobotSession(spec, runner, safety, driver, lab, recorder)
