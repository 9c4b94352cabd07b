"""Where the carry profile's rollouts send the person: their velocity now turning toward the
paper's most likely action (agents.icmpc.paper) of the side their own action makes likelier.

`Intent` is what `agents.icmpc.team.TeamRollout` steps the person's end with; `person_intent`
builds it from a tick's belief. Map frame, SI; planar points are complex numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from agents.icmpc import paper, winding
from agents.icmpc._common import unit
from agents.icmpc.mppi import FloatArray

if TYPE_CHECKING:
    from agents.icmpc.config import IcmpcConfig

__all__ = ["Intent", "person_intent"]


@dataclass(frozen=True, slots=True)
class Intent:
    """Where the person heads: the paper's most likely action under the believed strategy.

    Before the person is past `obstacle` (ahead of it along the obstacle-goal axis) they head
    along R(side pi/3) (o - h), round it on `side` (+1 LEFT, -1 RIGHT), afterwards along g - h,
    at `speed` m/s; their velocity turns from the measured one toward that heading with the
    time constant `tau` s, the further the more `firm` (0: it stays the measured velocity, 1:
    it becomes the intended one). `obstacle` None: the goal from the start.
    """

    obstacle: complex | None  # m
    goal: complex  # m
    side: float  # +1 LEFT, -1 RIGHT
    speed: float  # m/s
    tau: float  # s
    firm: float = 1.0  # 0..1

    def step(self, zh: np.ndarray, dh: complex, t: int, dt: float) -> np.ndarray:
        """The person's step `(K,)` (complex, m) over step t from their ends `zh` `(K,)`,
        blending the measured step `dh` into the intended one (mid-step time)."""
        blend = self.firm * (1.0 - math.exp(-(t + 0.5) * dt / self.tau))
        g = self.goal
        if self.obstacle is None:
            head = g - zh
        else:
            o = self.obstacle
            past = ((zh - o) * np.conj(g - o)).real > 0.0
            head = np.where(past, g - zh, (o - zh) * complex(0.5, self.side * 0.5 * math.sqrt(3)))
        head = head / np.maximum(np.abs(head), 1e-9)
        out: np.ndarray = (1.0 - blend) * dh + (blend * self.speed * dt) * head
        return out


def person_intent(
    cfg: IcmpcConfig,
    obstacles: FloatArray,
    goal: FloatArray,
    p_now: FloatArray,
    w_now: FloatArray,
    v_h: tuple[float, float],
    stick_dir: ArrayLike,
) -> Intent | None:
    """Where the rollouts send the person, or None with `person_tau` = 0 (their velocity held,
    as the paper has it).

    They head round the object's active obstacle (the nearest once all are passed; obstacles
    `(m, 2)` m, the stick centre `p_now` `(2,)` m and the trial's winding numbers `w_now`
    `(m,)` decide which) until they are past it, then to the goal `(2,)` m, at their speed
    `v_h` (m/s, at least `person_speed`), on the side the paper's posterior given their own
    action alone makes more likely (not the robot's action too: a robot would then only hear
    itself). The turn is as firm as that posterior leans (full from |P(LEFT) - P(RIGHT)| =
    `person_lean`; an undecided person keeps their velocity) and as the person leads: the
    stick's direction from the wrist to them, `stick_dir` `(2,)`, toward the goal (a person
    beside or behind the robot follows it).
    """
    if cfg.person_tau <= 0.0:
        return None
    speed = max(cfg.person_speed, math.hypot(*v_h))
    g = complex(goal[0], goal[1])
    m = obstacles.shape[0]
    if m == 0:
        return Intent(None, g, 1.0, speed, cfg.person_tau, 1.0)
    j = int(paper.active_obstacle(p_now, w_now, obstacles)[0])
    if j < 0:
        j = int(np.argmin(np.hypot(*(obstacles - p_now).T)))
    theirs = paper.posterior(p_now, v_h, (0.0, 0.0), w_now, obstacles, goal)[0]
    lean = float(theirs @ winding.strategy_signs(m)[:, j])  # E[sign]: LEFT -1 .. RIGHT +1
    o = complex(obstacles[j, 0], obstacles[j, 1])
    ahead = float(np.asarray(stick_dir, dtype=np.float64) @ unit(goal - p_now))
    firm = min(1.0, abs(lean) / cfg.person_lean) * max(0.0, ahead)
    return Intent(o, g, -1.0 if lean > 0.0 else 1.0, speed, cfg.person_tau, firm)
