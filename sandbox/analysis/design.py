"""The within-subject design a simulated study and a pilot share: condition orders and seeds.

* `condition_order(conditions, k)`: participant k meets permutation k mod n! of the conditions
  (the permutations of their given order, in `itertools.permutations` order), so any n!
  consecutive participants cover every order once.
* `trial_seed(seed, k, t)`: the seed of participant k's t-th trial of a condition, the same in
  every condition (common random numbers: the robots meet the same person on the same "day",
  so the within-subject difference is the robot's alone).
* `derive_seed(*entropy)`: any other seed of the design (practice rounds, questionnaire item
  orders), through `np.random.SeedSequence`.
"""

from __future__ import annotations

import itertools

import numpy as np

__all__ = ["condition_order", "derive_seed", "trial_seed"]


def derive_seed(*entropy: int) -> int:
    """A 32-bit seed from non-negative integers, through `np.random.SeedSequence`."""
    return int(np.random.SeedSequence([int(e) for e in entropy]).generate_state(1)[0])


def trial_seed(seed: int, participant: int, start_index: int) -> int:
    """The seed of participant k's trial from the start at `start_index` (any condition)."""
    return derive_seed(seed, participant, start_index)


def condition_order(conditions: tuple[str, ...], participant: int) -> tuple[str, ...]:
    """Participant k's condition order: permutation k mod n! of `conditions`."""
    perms = list(itertools.permutations(conditions))
    return perms[participant % len(perms)]
