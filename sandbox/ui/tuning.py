"""Live tuning of a controller's w_ent, w_obs, clearance and sample count from the keyboard.

Changes go to the agent through its `retune(**changes)` method (IC-MPC and Vanilla-MPC have
one); they take effect at the next plan. `TunedAgent` wraps the agent so every planning tick
records the values in use (`tune_w_ent`, ... in the decision info, hence in ticks.jsonl), and the
values carry over to the next trial, where they are applied before the recording opens.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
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
        cfg = getattr(agent, "inner", agent).config
        value = k.nudge(float(getattr(cfg, k.field)), direction)
        try:
            apply(agent, {k.field: value})
        except ValueError as exc:
            return f"{k.label}: {exc}"
        self.changes[k.field] = value
        return f"{k.label} = {k.text(value)}"

    def reset(self, agent: Any, defaults: Any) -> str:
        """Back to the config the trial was built with (`defaults`)."""
        self.changes.clear()
        if tunable(agent) and defaults is not None:
            apply(
                agent, {k.field: getattr(defaults, k.field) for k in KNOBS if not locked(agent, k)}
            )
        return "tuning reset to the defaults"

    def apply_to(self, agent: Any) -> None:
        """Carry the changes over to a new trial's agent (where they apply)."""
        if self.changes and tunable(agent):
            keep = {k.field for k in KNOBS if not locked(agent, k)}
            apply(agent, {f: v for f, v in self.changes.items() if f in keep})

    def rows(self, agent: Any) -> list[tuple[str, str, bool]]:
        """(label, value, selected) for the panel."""
        if not tunable(agent):
            return [("(none)", "this controller has no live tuning", False)]
        cfg = getattr(agent, "inner", agent).config
        return [
            (k.label, k.text(float(getattr(cfg, k.field))), i == self.index)
            for i, k in enumerate(KNOBS)
        ]


def apply(agent: Any, changes: dict[str, float]) -> None:
    """Send `changes` to the agent's `retune` (ints for integer knobs)."""
    if not changes:
        return
    typed = {
        f: (int(v) if any(k.field == f and k.integer for k in KNOBS) else v)
        for f, v in changes.items()
    }
    getattr(agent, "inner", agent).retune(**typed)


class TunedAgent:
    """Wraps an agent: same name, config and behaviour; adds the tuned values to the info."""

    def __init__(self, inner: Any) -> None:
        self.inner = inner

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

    def reset(self, scene: Any, start: str, rng: Any) -> None:
        """Reset the wrapped agent."""
        self.inner.reset(scene, start, rng)

    def act(self, obs: Observation) -> Decision:
        """The wrapped agent's decision with `tune_<field>` entries for the recording."""
        d = self.inner.act(obs)
        cfg = self.config
        if cfg is None or not tunable(self.inner):
            return d
        extra = {f"tune_{k.field}": float(getattr(cfg, k.field)) for k in KNOBS}
        if not all(math.isfinite(v) for v in extra.values()):
            return d
        return Decision(d.command, {**d.info, **extra})
