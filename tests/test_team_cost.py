"""The carry cost's passing sides: the labels the planner's update keeps to one of."""

from __future__ import annotations

import math

import numpy as np

from agents.icmpc.config import carry_config
from agents.icmpc.planner import team_weights
from agents.icmpc.team import N_STATE, PX, PY
from agents.icmpc.team_cost import TeamCost

BOXES = np.array([[0.5, 0.0], [0.5, -3.0]])  # two obstacles on the way down to the goal


def rollouts(ends_x: list[float], start=(0.5, 1.6), T: int = 30) -> np.ndarray:
    """Stick centres `(K, T)` walking from `start` down past y = -1, through x = each end."""
    states = np.zeros((len(ends_x), T, N_STATE))
    s = np.linspace(0.0, 1.0, T + 1)[1:]
    for k, x in enumerate(ends_x):
        states[k, :, PX] = start[0] + (x - start[0]) * np.sin(math.pi * s)
        states[k, :, PY] = start[1] + (-1.0 - start[1]) * s
    return states


def cost_at(start: tuple[float, float], w_now: list[float]) -> TeamCost:
    cost = TeamCost(team_weights(carry_config()), ())
    s0 = np.zeros(N_STATE)
    s0[PX], s0[PY] = start
    cost.context(s0, BOXES, w_now, (0.5, -5.0), 0.4, 0.91, (-2.0, 3.0, -6.0, 3.0), (0.0, 0.05))
    return cost


def test_rollouts_round_either_side_of_the_box_get_two_labels() -> None:
    cost = cost_at((0.5, 1.6), [0.0, 0.0])
    labels = cost.sides(rollouts([1.4, 1.2, -0.2, -0.4]))
    # +x is the LEFT side (winding < 0) of the nearer box; the far box plays no part yet
    assert list(labels) == [0, 0, 1, 1]


def test_a_side_already_taken_counts_from_the_trial_so_far() -> None:
    # the first box passed on the RIGHT (a quarter turn): the sides are the second box's, the
    # winding about it counted from the trial's so far
    cost = cost_at((0.0, -1.0), [0.25, 0.1])
    labels = cost.sides(rollouts([0.2, 0.3], start=(0.0, -1.0)))
    assert list(labels) == [1, 1]
    assert list(cost_at((0.0, -1.0), [0.25, -0.1]).sides(rollouts([0.2], start=(0.0, -1.0)))) == [0]
    assert list(cost_at((0.0, -4.0), [0.25, 0.25]).sides(rollouts([0.2, -0.2]))) == [0, 0]
