"""One trial, declared once: `TrialSpec`, and the recording's metadata made from it.

Every front end builds its trial from a `TrialSpec`: `rollout`, batches, simulated studies, the
pilot, the app and its live tuning (with the simulator, `sandbox.trial.build_trial`), and the
`robot` command (with the Stretch or the fake lab, `agents.stretch.session.build_robot_session`).
Names resolve through `agents.registry` (robots, people, settings sections) and
`scenes.loader`; `trial_meta` turns a spec and what was built from it into the `meta.json` of
its recording, the same way for every driver.

Standard library only: this runs on the robot.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, replace
from datetime import datetime
from typing import TYPE_CHECKING, Any

from agents.config import ConfigError, to_dict

if TYPE_CHECKING:
    from agents.protocols import Agent, Driver
    from agents.runner import EpisodeRunner, SafetyFilter

__all__ = ["DRIVERS", "TrialSpec", "describe", "runner_for", "trial_meta"]

DRIVERS = ("sim", "fake", "stretch")  # the simulator, the fake robot and lab, the real robot


@dataclass(frozen=True)
class TrialSpec:
    """What to run.

    Attributes:
        scene: scene name or path. start: start configuration name.
        robot: controller spec (`icmpc`, `icmpc:paper`, `vanilla`, `stop`, ...).
        human: person spec (`committed:left`, `population:3`, `keyboard`, ...); on the fake
            robot, the fake lab's simulated person; on the real robot, who motion capture tracks.
        seed: episode seed. max_time: s before `timeout`.
        overrides: `{section: {key: value}}` from `--set` or a TOML file (`agents.registry`
            lists the sections).
        driver: "sim" (the pymunk world), "fake" (the fake robot and lab on a virtual clock) or
            "stretch" (the real robot).
        out: recordings root, or None for no recording. name: run directory name (default:
            built from the other fields and the time). debug: record every array of the
            decision info (rollouts), not only small entries.
        mocap: the real robot's pose source (`natnet://SERVER`). dry_run: compute and record
            commands without moving the robot. inject: `KIND@SECONDS[+DURATION]` faults.
        speed: the fake clock's pace (None: as fast as possible, 1.0: real time).
    """

    scene: str = "lab"
    start: str = "side"
    robot: str = "icmpc"
    human: str = "committed:left"
    seed: int = 0
    max_time: float = 60.0  # s
    overrides: dict[str, dict[str, Any]] = field(default_factory=dict)
    driver: str = "sim"
    out: str | None = "recordings"
    name: str | None = None
    debug: bool = False
    mocap: str | None = None
    dry_run: bool = False
    inject: tuple[str, ...] = ()
    speed: float | None = None

    def __post_init__(self) -> None:
        if self.driver not in DRIVERS:
            raise ConfigError(f"--driver {self.driver!r}: expected one of {', '.join(DRIVERS)}")

    @property
    def scene_name(self) -> str:
        """The scene's name: its file stem when `scene` is a path."""
        return self.scene.replace("\\", "/").rsplit("/", 1)[-1].removesuffix(".toml")

    def run_name(self) -> str:
        """A readable, unique-ish run directory name.

        Simulated: `<scene>_<start>_<robot>_<human>_s<seed>_<time>`; on a robot:
        `robot_<scene>_<start>_<robot>_<driver>[_dry]_s<seed>_<time>`.
        """
        stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
        base = f"{self.scene_name}_{self.start}_{self.robot}"
        if self.driver == "sim":
            return f"{base}_{self.human}_s{self.seed}_{stamp}"
        dry = "_dry" if self.dry_run else ""
        return f"robot_{base}_{self.driver}{dry}_s{self.seed}_{stamp}"

    def but(self, **changes: Any) -> TrialSpec:
        """A copy with `changes` (`dataclasses.replace`)."""
        return replace(self, **changes)

    def section(self, name: str) -> dict[str, Any]:
        """The overrides of settings section `name` (empty when none)."""
        return dict(self.overrides.get(name) or {})


def describe(obj: Any) -> dict[str, Any]:
    """`{"name", "config"}` of a built agent or person, for the recording."""
    cfg = getattr(obj, "config", None)
    return {"name": getattr(obj, "name", type(obj).__name__), "config": to_dict(cfg)}


def trial_meta(
    spec: TrialSpec,
    scene: Any,
    agent: Any,
    human: Any,
    configs: Mapping[str, Any],
) -> dict[str, Any]:
    """The recording's metadata of the trial `spec`, built as `scene`, `agent`, `human`.

    Args:
        configs: the resolved config of each loop-side settings section the trial uses
            (`{"world": WorldConfig, "loop": ..., "safety": ...}`), recorded in full.

    Returns:
        The JSON-ready `meta.json` dict: the scene, start, seed, robot and person (spec, name
        and resolved config), every config of `configs`, the raw overrides and, for a robot
        driver, `kind = "robot"` with the driver's settings.
    """
    meta: dict[str, Any] = {}
    if spec.driver != "sim":
        meta["kind"] = "robot"
    meta.update(
        scene=asdict(scene),
        start=spec.start,
        seed=spec.seed,
        robot={"spec": spec.robot, **describe(agent)},
    )
    if human is not None:
        meta["human"] = {"spec": spec.human, **describe(human)}
        head = getattr(human, "head", None)  # the helmet motion capture tracks
        if head is not None:
            meta["human"]["head"] = to_dict(head.config)
    if spec.driver != "sim":
        meta["driver"] = {
            "kind": spec.driver,
            "dry_run": spec.dry_run,
            "mocap": spec.mocap,
            "person": spec.human if spec.driver == "fake" else None,
            "inject": list(spec.inject),
        }
    meta.update({section: to_dict(cfg) for section, cfg in configs.items()})
    meta["overrides"] = spec.overrides
    if spec.driver == "sim":
        meta["debug"] = spec.debug
    return meta


def runner_for(
    spec: TrialSpec,
    scene: Any,
    driver: Driver,
    agent: Agent,
    human: Any,
    configs: Mapping[str, Any],
    safety: SafetyFilter | None,
) -> EpisodeRunner:
    """The `EpisodeRunner` of `spec` on `driver`, recorded under `spec.out` (if set) with the
    metadata of `trial_meta`; `configs` must hold the trial's `"loop"` config.

    Raises:
        ConfigError: rates that do not fit together (the loop's control rate and the driver's
            tick rate), naming `loop.control_hz`.
    """
    from agents.recording import RunRecorder
    from agents.runner import EpisodeRunner

    recorder = None
    if spec.out is not None:
        recorder = RunRecorder(spec.out, spec.name or spec.run_name(), debug=spec.debug)
    meta = trial_meta(spec, scene, agent, human, configs)
    try:
        return EpisodeRunner(
            driver,
            agent,
            scene,
            spec.start,
            spec.seed,
            loop=configs["loop"],
            recorder=recorder,
            safety=safety,
            meta=meta,
        )
    except ValueError as exc:  # rates that do not fit together: a setting, not a bug
        raise ConfigError(f"loop.{exc}") from None
