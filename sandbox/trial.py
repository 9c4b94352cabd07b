"""Build one simulated trial from names: the one place that wires scene, world, agent and person.

Every front end (rollout, batches, studies, the app, pilots) goes through `build_trial`, so a
trial is configured and recorded the same way wherever it runs.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace
from datetime import datetime
from typing import Any

from agents.config import ConfigError, apply_overrides, to_dict
from agents.protocols import Agent, HumanInput
from agents.recording import RunRecorder
from agents.registry import make_agent, make_human
from agents.runner import EpisodeRunner, LoopConfig
from agents.safety import SafetyConfig, SafetyLayer
from scenes.loader import load_scene
from scenes.model import Scene


@dataclass(frozen=True)
class TrialSpec:
    """What to run: names resolve through `agents.registry` and `scenes.loader`.

    Attributes:
        scene: scene name or path. start: start configuration name.
        robot: controller spec (`icmpc`, `icmpc:paper`, `vanilla`, `stop`, ...).
        human: person spec (`committed:left`, ...). seed: episode seed.
        max_time: s before `timeout`. out: recordings root, or None for no recording.
        overrides: `{section: {key: value}}` from `--set` or a TOML file.
        debug: record every array of the decision info (rollouts), not only small entries.
        name: run directory name (default: built from the other fields and the time).
    """

    scene: str = "lab"
    start: str = "side"
    robot: str = "stop"
    human: str = "committed:left"
    seed: int = 0
    max_time: float = 60.0
    out: str | None = "recordings"
    overrides: dict[str, dict[str, Any]] = field(default_factory=dict)
    debug: bool = False
    name: str | None = None

    def run_name(self) -> str:
        """A readable, unique-ish run directory name."""
        stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
        scene = self.scene.rsplit("/", 1)[-1].removesuffix(".toml")
        return f"{scene}_{self.start}_{self.robot}_{self.human}_s{self.seed}_{stamp}"


def _describe(obj: Any) -> dict[str, Any]:
    cfg = getattr(obj, "config", None)
    return {"name": getattr(obj, "name", type(obj).__name__), "config": to_dict(cfg)}


def build_trial(
    spec: TrialSpec,
    *,
    scene: Scene | None = None,
    agent: Agent | None = None,
    human: HumanInput | None = None,
) -> EpisodeRunner:
    """An `EpisodeRunner` on a fresh `SimDriver`, ready for `run()` or `reset()`/`step()`.

    `scene`, `agent` and `human` may be passed in ready-made (the app's keyboard person, a
    replayed person); otherwise they are built from the spec's names.
    """
    from sandbox.sim_driver import SimDriver
    from sandbox.world import WorldConfig

    scene = scene or load_scene(spec.scene)
    scene.start(spec.start)  # fail early with the valid names
    ov = spec.overrides
    world_cfg = apply_overrides(WorldConfig(), ov.get("world"), "world")
    loop_ov = {"max_time": spec.max_time, **(ov.get("loop") or {})}  # --set loop.* wins
    loop = apply_overrides(LoopConfig(), loop_ov, "loop")
    safety_cfg = apply_overrides(SafetyConfig(), ov.get("safety"), "safety")
    agent = agent or make_agent(spec.robot, ov)
    human = human or make_human(spec.human, ov)
    driver = SimDriver(human, world_cfg)
    recorder = None
    if spec.out is not None:
        recorder = RunRecorder(spec.out, spec.name or spec.run_name(), debug=spec.debug)
    meta = {
        "scene": asdict(scene),
        "start": spec.start,
        "seed": spec.seed,
        "robot": {"spec": spec.robot, **_describe(agent)},
        "human": {"spec": spec.human, **_describe(human)},
        "world": to_dict(world_cfg),
        "loop": to_dict(loop),
        "safety": to_dict(safety_cfg),
        "overrides": ov,
        "debug": spec.debug,
    }
    # the robot's safety layer runs here too, so pilots rehearse it; plan overruns are only
    # recorded in the simulator (safety.overrun = "record"), so a loaded machine changes no run
    safety = SafetyLayer(safety_cfg) if safety_cfg.enabled else None
    try:
        return EpisodeRunner(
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
    except ValueError as exc:  # rates that do not fit together: a setting, not a bug
        raise ConfigError(f"loop.{exc}") from None


def check_trial_starts(spec: TrialSpec) -> None:
    """Build and start the trial of `spec` without recording it, then release it, so that a
    bad setting or a controller that refuses the scene (raised only when it is reset in the
    scene) is one error before a batch or a study begins instead of one per trial."""
    runner = build_trial(replace(spec, out=None))
    try:
        runner.reset()
    finally:
        runner.driver.close()
