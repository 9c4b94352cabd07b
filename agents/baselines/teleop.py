"""Teleoperation: a second person drives the robot (the study's practice rounds).

`TeleopAgent` forwards whatever its command source says, clipped to the Stretch's limits. The
source is any zero-argument callable returning a `RobotCommand` (or a `(v, omega)` pair); the
laptop side attaches one (a second keyboard cluster or a second gamepad) with `attach`. With no
source the robot stands still. Numpy and the standard library only, so it runs on the robot.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from agents.config import apply_overrides
from agents.types import STOP, Decision, Observation, RobotCommand

if TYPE_CHECKING:
    from scenes.model import Scene

CommandSource = Callable[[], "RobotCommand | tuple[float, float]"]

__all__ = ["TeleopAgent", "TeleopConfig", "make_teleop"]


@dataclass(frozen=True)
class TeleopConfig:
    """Limits applied to the operator's commands.

    Attributes:
        v_min: slowest (most backward) speed, m/s; 0 forbids reversing as in the study.
        v_max: fastest forward speed, m/s.
        omega_max: turn rate limit, rad/s, symmetric.
    """

    v_min: float = -0.3  # m/s
    v_max: float = 0.3  # m/s
    omega_max: float = 1.0  # rad/s

    def __post_init__(self) -> None:
        if not (self.v_min <= self.v_max):
            raise ValueError(f"v_max: expected a speed >= v_min = {self.v_min}, got {self.v_max}")
        if not self.omega_max >= 0:
            raise ValueError(f"omega_max: expected a rate >= 0 rad/s, got {self.omega_max}")


class TeleopAgent:
    """Drives the robot with an operator's commands.

    Args:
        config: command limits.
        source: where the commands come from (see the module docstring); None = stand still.
    """

    name = "teleop"

    def __init__(
        self, config: TeleopConfig | None = None, source: CommandSource | None = None
    ) -> None:
        self.config = config or TeleopConfig()
        self.source = source

    def attach(self, source: CommandSource | None) -> None:
        """Set (or, with None, remove) the command source."""
        self.source = source

    def reset(self, scene: Scene, start: str, rng: np.random.Generator) -> None:
        """Nothing to prepare: the operator decides."""

    def act(self, obs: Observation) -> Decision:
        """The operator's current command, clipped; STOP without a source or for NaN input."""
        if self.source is None:
            return Decision(STOP, {"teleop": "no operator"})
        raw = self.source()
        v, w = (raw.v, raw.omega) if isinstance(raw, RobotCommand) else (raw[0], raw[1])
        v, w = float(v), float(w)
        if not (math.isfinite(v) and math.isfinite(w)):
            return Decision(STOP, {"teleop": "non-finite input"})
        c = self.config
        cmd = RobotCommand(min(max(v, c.v_min), c.v_max), min(max(w, -c.omega_max), c.omega_max))
        return Decision(cmd, {"teleop": "operator", "cmd": (cmd.v, cmd.omega)})


def make_teleop(variant: str | None, overrides: Mapping[str, Mapping[str, Any]]) -> TeleopAgent:
    """Registry factory: `--robot teleop`, settings from `--set teleop.KEY=VALUE`."""
    cfg = apply_overrides(TeleopConfig(), overrides.get("teleop"), "teleop")
    return TeleopAgent(cfg)
