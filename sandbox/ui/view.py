"""What a frame of the world shows besides the tick (`Overlays`, `View`) and how the passing
strategies are named and coloured: LEFT / RIGHT of each obstacle, where the team's LEFT is on
screen, and the per-obstacle side marginals of a posterior over the 2^m strategies.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from sandbox.ui.theme import STRATEGY_COLOURS, THEME, Colour, Theme
from scenes.model import Scene


@dataclass
class Overlays:
    """Which overlays are on. `model` is the strategy index shown, or None for off."""

    belief: bool = True
    planner: bool = True
    model: int | None = None
    tuning: bool = True

    def all_on(self) -> bool:
        """True when every overlay is showing."""
        return self.belief and self.planner and self.model is not None and self.tuning

    def apply(self, action: str, n_strategies: int, *, tuning: bool = True) -> bool:
        """Apply an overlay key of `sandbox.input` ("belief", "planner", "model", "tuning",
        "overlays"); False when `action` is none of them. The model overlay cycles through
        the `n_strategies` strategies and then off; without `tuning` (a replay) that panel is
        left out."""
        if action == "belief":
            self.belief = not self.belief
        elif action == "planner":
            self.planner = not self.planner
        elif action == "model":
            nxt = 0 if self.model is None else self.model + 1
            self.model = nxt if nxt < n_strategies else None
        elif action == "tuning" and tuning:
            self.tuning = not self.tuning
        elif action == "overlays":
            on = not (self.belief and self.planner and self.model is not None)
            on = on or (tuning and not self.tuning)
            self.belief = self.planner = on
            self.tuning = on if tuning else self.tuning
            self.model = 0 if on else None
        else:
            return False
        return True


@dataclass
class View:
    """What a frame shows besides the tick: the scene, the trail, the overlays, the model."""

    scene: Scene
    overlays: Overlays = field(default_factory=Overlays)
    trail: Sequence[tuple[float, float]] | np.ndarray = ()  # stick-centre path, (k, 2) m
    profile: str | None = None  # "reference" / "paper": which model the model overlay uses
    plan_dt: float = 0.25  # s per plan step, for the person's predicted path


def strategy_colour(i: int, n: int, theme: Theme = THEME) -> Colour:
    """LEFT/RIGHT colours for one obstacle; the palette for more strategies."""
    if n == 2:
        return theme.left if i == 0 else theme.right
    return STRATEGY_COLOURS[i % len(STRATEGY_COLOURS)]


SIDE_NAMES = ("LEFT", "RIGHT")
OPPOSITE = {"right": "left", "left": "right", "up": "down", "down": "up"}


def strategy_name(k: int, m: int) -> str:
    """The name of strategy `k` of `m` obstacles: LEFT / RIGHT for one, L,R,... for several."""
    if m == 1:
        return SIDE_NAMES[k]
    return ",".join("LR"[(k >> (m - 1 - i)) & 1] for i in range(m))


def left_on_screen(scene: Scene) -> str | None:
    """Where the team's LEFT of the first obstacle is on screen ("right", "left", "up",
    "down"): LEFT is the left side facing the goal from the obstacle, and the screen shows
    map +x to the right and +y up. None without obstacles."""
    if not scene.obstacles:
        return None
    d = np.asarray(scene.goal, float) - np.asarray(scene.obstacles[0].centre, float)
    lx, ly = -d[1], d[0]  # R(+pi/2) of the direction to the goal
    if abs(lx) >= abs(ly):
        return "right" if lx > 0 else "left"
    return "up" if ly > 0 else "down"


def side_marginals(posterior: Sequence[float], m: int) -> np.ndarray:
    """P(RIGHT of obstacle i) `(m,)` from a posterior over the 2^m strategies."""
    p = np.asarray(posterior, dtype=float).reshape(-1)
    if m == 0 or p.size != 2**m:
        return np.full(m, 0.5)
    idx = np.arange(2**m)
    bits = (idx[:, None] >> np.arange(m - 1, -1, -1)) & 1  # 1 = RIGHT, first obstacle high bit
    return (p[:, None] * bits).sum(axis=0)
