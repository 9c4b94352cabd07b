"""Wire one robot trial: the Stretch (or the fake lab), motion capture, the agent, the safety
layer and the recorder, around the same `EpisodeRunner` as the simulator (tick = control =
15 Hz). `main.py robot` and the tests build trials here.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from datetime import datetime
from typing import Any

from agents.config import ConfigError, apply_overrides, to_dict
from agents.recording import RunRecorder
from agents.registry import make_agent, make_human
from agents.runner import EpisodeRunner, LoopConfig
from agents.safety import SafetyConfig, SafetyLayer
from agents.stretch.clock import VirtualClock
from agents.stretch.driver import StretchConfig, StretchDriver
from agents.stretch.fake import FakeLab, RehearsalDriver
from agents.stretch.faults import LASTING, FaultSchedule, FaultyAgent
from agents.stretch.mocap import MocapConfig, open_source
from scenes.loader import load_scene

DRIVERS = ("stretch", "fake")


@dataclass(frozen=True)
class RobotSpec:
    """One robot trial.

    Attributes:
        scene, start: scene name or path, start configuration. robot: controller spec.
        driver: "stretch" (the real robot) or "fake" (the fake lab on a virtual clock).
        mocap: pose source URL (natnet://...); the fake lab streams its own.
        dry_run: compute and record commands without moving the robot.
        inject: `KIND@SECONDS[+DURATION]` faults (lasting kinds need the fake lab).
        max_time: s. seed: episode seed. out: recordings root or None.
        overrides: `{section: {key: value}}` (stretch, mocap, safety, loop, agent sections).
        person: the fake lab's simulated person. speed: the fake clock's pace (None: as fast
            as possible, 1.0: real time). name: run directory name.
    """

    scene: str = "lab"
    start: str = "side"
    robot: str = "icmpc"
    driver: str = "stretch"
    mocap: str | None = None
    dry_run: bool = False
    inject: tuple[str, ...] = ()
    max_time: float = 60.0
    seed: int = 0
    out: str | None = "recordings"
    overrides: dict[str, dict[str, Any]] = field(default_factory=dict)
    person: str = "committed:left"
    speed: float | None = None
    name: str | None = None

    def run_name(self) -> str:
        """robot_<scene>_<start>_<robot>_<driver>[_dry]_s<seed>_<time>."""
        stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
        scene = self.scene.rsplit("/", 1)[-1].removesuffix(".toml")
        dry = "_dry" if self.dry_run else ""
        return f"robot_{scene}_{self.start}_{self.robot}_{self.driver}{dry}_s{self.seed}_{stamp}"


@dataclass
class RobotSession:
    """What `build_robot_session` made: run `runner.run(on_tick)`."""

    spec: RobotSpec
    runner: EpisodeRunner
    safety: SafetyLayer
    driver: StretchDriver
    lab: FakeLab | None
    recorder: RunRecorder | None


def build_robot_session(spec: RobotSpec) -> RobotSession:
    """Build the trial of `spec`; bad input raises ConfigError (or a registry/scene error)."""
    if spec.driver not in DRIVERS:
        raise ConfigError(f"--driver {spec.driver!r}: expected one of {', '.join(DRIVERS)}")
    scene = load_scene(spec.scene)
    try:
        scene.start(spec.start)
    except KeyError as exc:
        raise ConfigError(str(exc.args[0])) from None
    ov = spec.overrides
    stretch_cfg = apply_overrides(StretchConfig(), ov.get("stretch"), "stretch")
    mocap_cfg = apply_overrides(MocapConfig(), ov.get("mocap"), "mocap")
    safety_cfg = apply_overrides(SafetyConfig(overrun="enforce"), ov.get("safety"), "safety")
    if not safety_cfg.enabled:
        raise ConfigError("safety.enabled: the safety layer cannot be turned off on the robot")
    loop_ov = dict(ov.get("loop") or {})
    if "control_hz" in loop_ov:
        raise ConfigError("loop.control_hz: on the robot control runs at stretch.tick_hz")
    loop = apply_overrides(
        LoopConfig(control_hz=stretch_cfg.tick_hz, max_time=spec.max_time), loop_ov, "loop"
    )
    faults = FaultSchedule.parse(spec.inject)
    agent: Any = make_agent(spec.robot, ov)
    if faults.faults:
        agent = FaultyAgent(agent, faults)
    lab = None
    if spec.driver == "fake":
        if spec.mocap:
            raise ConfigError("--mocap: the fake driver streams its own motion capture")
        clock = VirtualClock(speed=spec.speed)
        person = make_human(spec.person, ov)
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
        driver = StretchDriver(source, stretch_cfg, mocap_config=mocap_cfg, dry_run=spec.dry_run)
    recorder = None
    if spec.out is not None:
        recorder = RunRecorder(spec.out, spec.name or spec.run_name())
    meta = {
        "kind": "robot",
        "scene": asdict(scene),
        "start": spec.start,
        "seed": spec.seed,
        "robot": {
            "spec": spec.robot,
            "name": agent.name,
            "config": to_dict(getattr(agent, "config", None)),
        },
        "driver": {
            "kind": spec.driver,
            "dry_run": spec.dry_run,
            "mocap": spec.mocap,
            "person": spec.person if lab else None,
            "inject": list(spec.inject),
        },
        "stretch": to_dict(stretch_cfg),
        "mocap": to_dict(mocap_cfg),
        "safety": to_dict(safety_cfg),
        "loop": to_dict(loop),
        "overrides": ov,
    }
    safety = SafetyLayer(safety_cfg)
    runner = EpisodeRunner(
        driver,
        agent,
        scene,
        spec.start,
        spec.seed,
        loop=loop,
        recorder=recorder,
        safety=safety,
        meta=meta,
    )
    return RobotSession(spec, runner, safety, driver, lab, recorder)
