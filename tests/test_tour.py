"""The demo's comparison page shows what it says: with its person, start and seed, IC-MPC's
belief settles sooner than Vanilla-MPC's (a headless run of the page's two trials)."""

from __future__ import annotations

import numpy as np

from agents.spec import TrialSpec
from sandbox.trial import build_trial
from sandbox.ui.tour import PAGES


def entropy(robot: str, human: str, start: str) -> tuple[np.ndarray, np.ndarray, str]:
    """(t s, entropy bits) at every plan of the page's trial with `robot`, and its outcome."""
    runner = build_trial(TrialSpec(start=start, robot=robot, human=human, max_time=30, out=None))
    runner.reset()
    t, h = [], []
    while not runner.done:
        tick = runner.step()
        if tick.decided:
            t.append(tick.t)
            h.append(float(tick.info["entropy_bits"]))
    assert runner.outcome is not None
    return np.array(t), np.array(h), runner.outcome.kind


def settled(t: np.ndarray, h: np.ndarray) -> float:
    """When the entropy fell below 0.1 bit for good, s (inf: never)."""
    above = np.nonzero(h >= 0.1)[0]
    if len(above) == 0:
        return float(t[0])
    return float(t[above[-1] + 1]) if above[-1] + 1 < len(t) else float("inf")


def test_the_comparison_page_shows_ic_mpc_settling_sooner() -> None:
    page = next(p for p in PAGES if p.compare)
    assert (page.robot, page.compare) == ("icmpc", "vanilla")
    ti, hi, _ = entropy(page.robot, page.human, page.start)
    tv, hv, _ = entropy(page.compare, page.human, page.start)
    window = slice(int(np.searchsorted(ti, 3.0)), int(np.searchsorted(ti, 6.0)))
    assert hv[window].mean() - hi[window].mean() > 0.3  # visibly apart on the plot
    assert settled(ti, hi) + 1.0 < settled(tv, hv)
