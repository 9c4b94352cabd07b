"""Build one simulated trial from its `TrialSpec`: the one place that wires scene, world, agent
and person in the simulator.

Every simulated front end (rollout, batches, studies, the app, pilots) goes through
`build_trial`, so a trial is configured and recorded the same way wherever it runs; the robot's
counterpart is `agents.stretch.session.build_robot_session`, from the same spec.
"""

from __future__ import annotations

from agents.config import ConfigError
from agents.protocols import Agent, HumanInput
from agents.registry import make_agent, make_human, section_config
from agents.runner import EpisodeRunner
from agents.safety import SafetyLayer
from agents.spec import TrialSpec, runner_for
from scenes.loader import load_scene
from scenes.model import Scene

__all__ = ["TrialSpec", "build_trial", "check_trial_starts"]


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

    if spec.driver != "sim":
        raise ConfigError(f"driver {spec.driver!r}: build it with build_robot_session")
    scene = scene or load_scene(spec.scene)
    scene.start(spec.start)  # fail early with the valid names
    ov = spec.overrides
    world_cfg = section_config("world", ov)
    loop_ov = {"loop": {"max_time": spec.max_time, **spec.section("loop")}}  # loop.* wins
    loop = section_config("loop", loop_ov)
    safety_cfg = section_config("safety", ov)
    if safety_cfg.overrun == "enforce":  # the machine's load would decide the trial's course
        raise ConfigError(
            "safety.overrun: expected record or ignore in the simulator (enforce stops the "
            "robot when a plan is slow on this machine; rehearse it with robot --driver fake)"
        )
    agent = agent or make_agent(spec.robot, ov)
    human = human or make_human(spec.human, ov)
    driver = SimDriver(human, world_cfg)
    configs = {"world": world_cfg, "loop": loop, "safety": safety_cfg}
    # the robot's safety layer runs here too, so pilots rehearse it; plan overruns are only
    # recorded in the simulator (safety.overrun = "record"), so a loaded machine changes no run
    safety = SafetyLayer(safety_cfg) if safety_cfg.enabled else None
    return runner_for(spec, scene, driver, agent, human, configs, safety)


def check_trial_starts(spec: TrialSpec) -> None:
    """Build and start the trial of `spec` without recording it, then release it, so that a
    bad setting or a controller that refuses the scene (raised only when it is reset in the
    scene) is one error before a batch or a study begins instead of one per trial."""
    runner = build_trial(spec.but(out=None))
    try:
        runner.reset()
    finally:
        runner.driver.close()
