"""A short pilot study file for tests: IC-MPC against Vanilla-MPC with a simulated person."""

from __future__ import annotations


def short_study(max_time: float = 1.5, practice_rounds: int = 1) -> str:
    """The text of a two-condition study file with trials of `max_time` s and
    `practice_rounds` stopped-robot practice rounds (teleop when someone is at the keys)."""
    return f"""
description = "a short pilot for tests"
max_time = {max_time}
[practice]
rounds = {practice_rounds}
robot = "teleop"
[auto]
human = "committed:random"
practice_robot = "stop"
[conditions.icmpc]
label = "IC-MPC"
robot = "icmpc"
[conditions.vanilla]
label = "Vanilla-MPC"
robot = "vanilla"
"""
