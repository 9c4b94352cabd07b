"""The app's trials: each one an `EpisodeRunner` from `sandbox.trial.build_trial` (recorded the
same way as headless runs), advanced one `step()` at a time, with what the HUD shows about it
(entropy trace, stick trail, the log of outcomes, `hud_state`). It draws nothing and reads no
clock.

A trial can wait for its person (`begin(wait=True)`): it is reset and drawn from its start
state (`EpisodeRunner.preview`), but its recording opens and its first tick is taken only at
`go()` (the person's first move or Space), so nothing is simulated or recorded while the
person reads the screen."""

from __future__ import annotations

import math
from collections import deque
from typing import Any

import numpy as np

from agents.registry import AGENTS, make_agent, split_spec
from agents.runner import EpisodeRunner
from agents.spec import TrialSpec
from agents.types import Event, Tick
from sandbox.input import HubHuman, InputHub
from sandbox.progress import TrialProgress
from sandbox.trial import build_trial
from sandbox.ui.hud import EntropyTrace, HudState
from sandbox.ui.render import OPPOSITE, left_on_screen
from sandbox.ui.tuning import TunedAgent, Tuner
from scenes.model import Scene

# events the screen explains as they happen (the rest are in the recording)
SHOWN_EVENTS = ("safety_stop", "safety_resume", "geofence_turn", "wrist_limit", "contact")
LOW_BITS = 0.1  # entropy below which the belief has settled, bits (the study's threshold)
CONTROLLERS = ("icmpc", "vanilla", "icmpc:paper", "straight", "stop")
KEYBOARD = ("keyboard", "interactive", "pad", "joystick")  # --human names for the live person
TITLES = {
    "icmpc": "IC-MPC",
    "vanilla": "Vanilla-MPC",
    "icmpc:paper": "IC-MPC (paper)",
    "vrnn": "VRNN",
}


def controller_cycle(first: str) -> list[str]:
    """`first`, then the study's controllers that are registered, in order."""
    return [first] + [c for c in CONTROLLERS if c != first and split_spec(c)[0] in AGENTS]


class LiveTrial:
    """The current trial and the session's history of trials."""

    def __init__(self, spec: TrialSpec, scene: Scene, hub: InputHub, tuner: Tuner) -> None:
        """`spec` is the first trial; later trials change its robot, start and person."""
        self.spec, self.scene, self.hub, self.tuner = spec, scene, hub, tuner
        self.robot, self.start, self.human = spec.robot, spec.start, spec.human
        self.cycle = controller_cycle(spec.robot)
        self.runner: EpisodeRunner | None = None
        self.agent: Any = None
        self.defaults: Any = None  # the config the agent was built with (tuning reset)
        self.tick: Tick | None = None
        self.trial_no = 0
        self.trace = EntropyTrace()
        self.trail: deque[tuple[float, float]] = deque(maxlen=4000)
        self.trials: list[tuple[str, bool]] = []  # (text, success) per finished trial
        self.waiting = False  # reset, waiting for the person's first move or Space
        self.low_since: float | None = None  # s since which the entropy stays below LOW_BITS
        self.progress = TrialProgress()
        self.events: list[Event] = []  # this tick's events the screen explains (safety, wrist)
        self._recorder: Any = None
        self._logged = False

    @property
    def done(self) -> bool:
        """True when the current trial has ended (or there is none)."""
        return self.runner is None or self.runner.done

    @property
    def interactive(self) -> bool:
        """True when the keyboard or a pad walks the person."""
        return self.human in KEYBOARD

    def _make_agent(self, robot: str) -> TunedAgent:
        agent = make_agent(robot, self.spec.overrides)
        if hasattr(agent, "attach") and split_spec(robot)[0] == "teleop":
            agent.attach(self.hub.robot_command)
        self.defaults = getattr(agent, "config", None)
        wrapped = TunedAgent(agent)
        self.tuner.apply_to(wrapped)
        return wrapped

    def begin(
        self,
        robot: str | None = None,
        start: str | None = None,
        human: str | None = None,
        *,
        wait: bool | None = None,
    ) -> None:
        """End the current trial (recorded as aborted) and start a new one: take its first
        tick, or with `wait` (default: when the keyboard or a pad walks the person) show its
        start state and wait for `go()`.

        Raises whatever building or resetting the trial raises (e.g. ValueError for the
        reference IC-MPC in a scene with several obstacles); the old trial is closed first.
        """
        self.discard("aborted", "operator started a new trial")
        robot, start, human = robot or self.robot, start or self.start, human or self.human
        agent = self._make_agent(robot)
        live_person = human in KEYBOARD
        spec = self.spec.but(robot=robot, start=start, human="keyboard" if live_person else human)
        person = HubHuman(self.hub) if live_person else None
        runner = build_trial(spec, scene=self.scene, agent=agent, human=person)
        self.waiting = live_person if wait is None else wait
        self._recorder = None
        if self.waiting:  # the recording opens at the first move
            self._recorder, runner.recorder = runner.recorder, None
        runner.reset()
        self.robot, self.start, self.human, self.agent, self.runner = (
            robot,
            start,
            human,
            agent,
            runner,
        )
        self.trial_no += 1
        self.trace.clear()
        self.trail.clear()
        self.progress = TrialProgress()
        self.events = []
        self.low_since = None
        self._logged = False
        if self.waiting:
            self.tick = runner.preview()
        else:
            self.advance()  # the first tick, so there is something to draw even when paused

    def go(self) -> None:
        """Start the waiting trial: open its recording; the next `advance()` is its tick 0."""
        if not self.waiting or self.runner is None:
            return
        self.waiting = False
        if self._recorder is not None:
            self.runner.recorder, self._recorder = self._recorder, None
            self.runner.recorder.open(self.runner.meta)

    def discard(self, kind: str, cause: str) -> None:
        """End the current trial now (recorded with `kind`, `cause`) and free its world."""
        if self.runner is None:
            return
        try:
            if not self.runner.done:
                self.runner.abort(kind, cause)
        finally:
            self.runner.driver.close()
            self.runner = None

    def advance(self) -> None:
        """One `runner.step()` (nothing once the trial is over)."""
        if self.runner is None or self.runner.done:
            return
        tick = self.tick = self.runner.step()
        self.events.extend(e for e in tick.events if e.kind in SHOWN_EVENTS)
        self.progress.add(tick, self.scene)
        if "entropy_bits" in tick.info:
            h = float(tick.info["entropy_bits"])
            self.trace.add(tick.t, h)
            if h >= LOW_BITS:
                self.low_since = None
            elif self.low_since is None:
                self.low_since = tick.t
        stick = tick.truth.get("stick")
        xy = stick[:2] if stick is not None else tick.obs.tf_map_robot[:2]
        self.trail.append((float(xy[0]), float(xy[1])))
        if self.runner.done and not self._logged:
            self._logged = True
            o = self.runner.outcome
            assert o is not None
            what = f"{o.t:.1f} s" if o.success else o.kind.replace("_", " ")
            if o.kind == "timeout" and math.isfinite(self.progress.closest_m):
                what += f", {self.progress.closest_m:.2f} m short"
            self.trials.append((f"{self.trial_no}. {self.start}, {self.robot}: {what}", o.success))

    def next_robot(self, direction: int) -> list[str]:
        """Start a trial with the next (or previous) controller that can run here; notices."""
        notes: list[str] = []
        i = self.cycle.index(self.robot) if self.robot in self.cycle else 0
        for _ in range(len(self.cycle)):
            i = (i + direction) % len(self.cycle)
            try:
                self.begin(robot=self.cycle[i])
                return notes + [f"controller: {self.cycle[i]}"]
            except (ValueError, ImportError) as exc:  # e.g. reference IC-MPC on 2 obstacles
                notes.append(f"{self.cycle[i]} cannot run here: {exc}")
        return notes

    def next_start(self) -> str:
        """Start a trial from the scene's next start configuration; a notice."""
        names = self.scene.start_names
        self.begin(start=names[(names.index(self.start) + 1) % len(names)])
        return f"start: {self.start}"

    @property
    def profile(self) -> str | None:
        """The controller's inference profile ("reference", "paper") for the model overlay."""
        return getattr(getattr(self.agent, "config", None), "profile", None)

    @property
    def plan_dt(self) -> float:
        """Seconds per plan step, for the person's predicted path."""
        return float(getattr(getattr(self.agent, "config", None), "dt", 0.25))

    def explain_outcome(self) -> str | None:
        """The line under a failed trial's banner: its cause, and for a timeout how close the
        stick got and what held the team up."""
        o = self.runner.outcome if self.runner is not None else None
        if o is None:
            return None
        if o.kind == "timeout":
            return f"{o.cause}: {self.progress.explain()}"
        return o.cause

    def hud_state(self, state: str, speed: float, frame_ms: float | None) -> HudState:
        """What the panel says about this trial: the controller, scene, start and trial number,
        the status (`state`: waiting, running, paused, finished; t s, the slow-motion factor
        `speed` when not 1, the largest grasp pull N), who walks the person, the tuning rows
        and the trial log; `frame_ms` is the app's recent work per frame."""
        tick = self.tick
        t = tick.t if tick is not None else 0.0
        status = f"t = {t:4.1f} s" + ("" if speed == 1 else f"   slow motion {speed:g}x")
        if tick is not None and "grasp_force" in tick.truth:
            f = np.asarray(tick.truth["grasp_force"], dtype=float)
            status += f"   pull {float(np.max(f)):3.0f} N"
        return HudState(
            title=TITLES.get(self.robot, self.robot),
            subtitle=f"{self.scene.name}, start {self.start}, trial {self.trial_no}",
            state=state,
            status=status,
            person=self.hub.person_source if self.interactive else self.human,
            tuning=self.tuner.rows(self.agent),
            trials=self.trials,
            frame_ms=frame_ms,
            side_hint=side_hint(self.scene),
        )


EVENT_TEXT = {
    "safety_stop": "safety stop",
    "safety_resume": "safety: moving again",
    "geofence_turn": "geofence",
    "wrist_limit": "wrist stop",
    "contact": "contact",
}


def side_hint(scene: Scene) -> str:
    """The panel's line on what LEFT and RIGHT mean in `scene` ("" without obstacles)."""
    side = left_on_screen(scene)
    if side is None:
        return ""
    return f"the team's sides facing the goal: LEFT is screen-{side}"


def event_text(e: Event) -> str:
    """A safety, geofence or wrist event as one short line for the screen."""
    return f"{e.t:5.1f} s  {EVENT_TEXT.get(e.kind, e.kind)}: {e.cause}"[:110]


def start_card(live: LiveTrial, scene: Scene) -> tuple[str, list[str]]:
    """The title and lines of a waiting trial's start screen."""
    title = f"Ready: you and {TITLES.get(live.robot, live.robot)}, {scene.name} from {live.start}"
    lines = [
        "The trial starts when you walk (W A S D or the arrows, a gamepad's stick) or press Space.",
        "You are the person (pink). Carry the stick with the robot to the green goal, past the "
        "red box on either side: the robot has to read from the stick which side you mean.",
    ]
    side = left_on_screen(scene)
    if side is not None:
        lines.append(
            f"LEFT and RIGHT are the team's sides when facing the goal: here LEFT is screen-"
            f"{side}, RIGHT screen-{OPPOSITE[side]} (the arrows on the markers point to the goal)."
        )
    lines.append("H: every key · 1-4: what the robot thinks · C: controller · N: start · Esc: quit")
    return title, lines
