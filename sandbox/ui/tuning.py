"""Live tuning of a controller's w_ent, w_obs, clearance and sample count from the keyboard.

`TunedAgent` wraps the agent; a change asked for with the keys is held until the wrapper's next
plan, which applies it through the agent's `retune(**changes)` (IC-MPC and Vanilla-MPC have
one) and records it in that plan's decision info (`tune_w_ent`, ... : the new values, only at
the plan where they took effect, hence in ticks.jsonl). The re-simulation of `main.py check`
wraps the agent the same way with the recorded changes by plan number (`schedule`), so a tuned
trial reproduces, and an untouched one records nothing the plain agent does not. The values
carry over to the next trial, where they take effect at its first plan.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

from agents.types import Decision, Observation


@dataclass(frozen=True)
class Knob:
    """One tunable parameter: config field, label, step (additive, or a factor), bounds."""

    field: str
    label: str
    step: float
    lo: float
    hi: float
    factor: bool = False  # multiply/divide by `step` instead of adding
    unit: str = ""
    integer: bool = False

    def nudge(self, value: float, direction: int) -> float:
        """The next value up (+1) or down (-1), within bounds."""
        if self.factor:
            v = value * (self.step if direction > 0 else 1.0 / self.step)
        else:
            v = round((value + direction * self.step) / self.step) * self.step
        v = min(max(v, self.lo), self.hi)
        return float(round(v)) if self.integer else float(round(v, 6))

    def text(self, value: float) -> str:
        """The value as shown on screen."""
        if self.integer:
            return f"{int(value)}{self.unit}"
        return f"{value:.2f}{self.unit}"


KNOBS: tuple[Knob, ...] = (
    Knob("w_ent", "w_ent", 0.25, 0.0, 20.0),
    Knob("w_obs", "w_obs", 0.25, 0.0, 20.0),
    Knob("clearance", "clearance", 0.05, 0.05, 2.0, unit=" m"),
    Knob("samples", "samples K", 2.0, 10, 10000, factor=True, integer=True),
)


def tunable(agent: Any) -> bool:
    """True when the agent has a `retune` method and a config with the knobs' fields."""
    inner = getattr(agent, "inner", agent)
    cfg = getattr(inner, "config", None)
    return callable(getattr(inner, "retune", None)) and all(hasattr(cfg, k.field) for k in KNOBS)


def locked(agent: Any, knob: Knob) -> bool:
    """Vanilla-MPC has no entropy term: its w_ent stays 0."""
    inner = getattr(agent, "inner", agent)
    return knob.field == "w_ent" and str(getattr(inner, "name", "")).startswith("vanilla")


class Tuner:
    """The selected knob and the changes made so far (kept across trials)."""

    def __init__(self) -> None:
        self.index = 0
        self.changes: dict[str, float] = {}

    @property
    def knob(self) -> Knob:
        """The knob that -/+ change."""
        return KNOBS[self.index]

    def next(self) -> None:
        """Select the next knob."""
        self.index = (self.index + 1) % len(KNOBS)

    def nudge(self, agent: Any, direction: int) -> str:
        """Change the selected knob on `agent`; returns a notice for the screen."""
        k = self.knob
        if not tunable(agent):
            return f"{getattr(agent, 'name', 'this controller')} has no live tuning"
        if locked(agent, k):
            return "Vanilla-MPC has no entropy term (w_ent stays 0)"
        cfg = _config(agent)
        value = k.nudge(float(getattr(cfg, k.field)), direction)
        try:
            request(agent, {k.field: value})
        except ValueError as exc:
            return f"{k.label}: {exc}"
        self.changes[k.field] = value
        return f"{k.label} = {k.text(value)}"

    def reset(self, agent: Any, defaults: Any) -> str:
        """Back to the config the trial was built with (`defaults`)."""
        self.changes.clear()
        if tunable(agent) and defaults is not None:
            request(
                agent, {k.field: getattr(defaults, k.field) for k in KNOBS if not locked(agent, k)}
            )
        return "tuning reset to the defaults"

    def apply_to(self, agent: Any) -> None:
        """Carry the changes over to a new trial's agent (where they apply)."""
        if self.changes and tunable(agent):
            keep = {k.field for k in KNOBS if not locked(agent, k)}
            request(agent, {f: v for f, v in self.changes.items() if f in keep})

    def rows(self, agent: Any) -> list[tuple[str, str, bool]]:
        """(label, value, selected) for the panel."""
        if not tunable(agent):
            return [("(none)", "this controller has no live tuning", False)]
        cfg = _config(agent)
        return [
            (k.label, k.text(float(getattr(cfg, k.field))), i == self.index)
            for i, k in enumerate(KNOBS)
        ]


def _typed(changes: Mapping[str, float]) -> dict[str, Any]:
    """`changes` with ints for the integer knobs."""
    integer = {k.field for k in KNOBS if k.integer}
    return {f: (int(v) if f in integer else v) for f, v in changes.items()}


def _config(agent: Any) -> Any:
    """The config the agent plans with from its next plan (with the changes it holds)."""
    preview = getattr(agent, "preview", None)
    return preview() if callable(preview) else getattr(agent, "inner", agent).config


def request(agent: Any, changes: Mapping[str, float]) -> None:
    """Ask for `changes` at the agent's next plan (a `TunedAgent`), or apply them now.

    Raises:
        ValueError: a value the agent's config refuses (nothing is changed).
    """
    if not changes:
        return
    if isinstance(agent, TunedAgent):
        agent.request(changes)
    else:
        apply(agent, changes)


def apply(agent: Any, changes: Mapping[str, float]) -> None:
    """Send `changes` to the agent's `retune` now (ints for integer knobs)."""
    if changes:
        getattr(agent, "inner", agent).retune(**_typed(changes))


class TunedAgent:
    """Wraps an agent: same name, config and behaviour; changes take effect at its next plan
    and are recorded there.

    Args:
        inner: the agent.
        schedule: changes to apply by plan number (0 = the first plan): a re-simulation's
            recorded tuning.
    """

    def __init__(self, inner: Any, schedule: Mapping[int, Mapping[str, float]] | None = None):
        self.inner = inner
        self.schedule = {int(k): dict(v) for k, v in (schedule or {}).items()}
        self.pending: dict[str, float] = {}
        self.plans = 0

    @property
    def name(self) -> str:
        """The wrapped agent's name."""
        return str(self.inner.name)

    @name.setter
    def name(self, value: str) -> None:
        self.inner.name = value

    @property
    def config(self) -> Any:
        """The wrapped agent's current config."""
        return getattr(self.inner, "config", None)

    def preview(self) -> Any:
        """The config from the next plan on: the current one with the held changes."""
        cfg = self.config
        return replace(cfg, **_typed(self.pending)) if cfg is not None and self.pending else cfg

    def request(self, changes: Mapping[str, float]) -> None:
        """Hold `changes` for the next plan.

        Raises:
            ValueError: a value the agent's config refuses (nothing is held).
        """
        cfg = self.config
        if cfg is None:
            raise ValueError(f"{self.name} has no config to tune")
        replace(cfg, **_typed({**self.pending, **changes}))  # validates as the agent will
        self.pending.update(changes)

    def reset(self, scene: Any, start: str, rng: Any) -> None:
        """Reset the wrapped agent; plans are counted from here."""
        self.inner.reset(scene, start, rng)
        self.plans = 0

    def act(self, obs: Observation) -> Decision:
        """Apply the changes due at this plan, then the wrapped agent's decision, with a
        `tune_<field>` entry per change when there were any."""
        changes = {**self.schedule.get(self.plans, {}), **self.pending}
        self.pending = {}
        self.plans += 1
        if changes:
            apply(self.inner, changes)
        d = self.inner.act(obs)
        if not changes:
            return d
        tuned = {f"tune_{f}": float(v) for f, v in changes.items()}
        return Decision(d.command, {**d.info, **tuned})
