"""The population's traits: their distributions, the settings they replace, one participant's draw.

`PopulationConfig` holds the ranges (`--set population.KEY=VALUE`); `draw(cfg, rng, index)` draws
one `Participant` (decision style by quota, every continuous trait in a fixed order) on top of
the `Bases` every participant starts from; `bases_from(overrides)` makes those bases and refuses
an override of a trait the population draws (`DRAWN` names the range to set instead). The person
a participant is, and the registry's `population[:K]`, are `agents.humans.population`'s.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from agents.config import ConfigError, apply_overrides
from agents.humans.gait import GaitConfig
from agents.humans.responsive import ResponsiveConfig
from agents.humans.switcher import SwitcherConfig
from agents.humans.walking import CommittedConfig

__all__ = [
    "BLOCK",
    "DRAWN",
    "RANGES",
    "Bases",
    "Participant",
    "PopulationConfig",
    "Range",
    "bases_from",
    "draw",
]

Range = tuple[float, float]


@dataclass(frozen=True, slots=True)
class PopulationConfig:
    """The population's distributions (`--set population.KEY=VALUE`). Ranges are uniform.

    Attributes:
        seed: the population's seed; participant K is drawn from SeedSequence([seed, K]).
        p_committed, p_switcher: shares of those decision styles (the rest are responsive).
        speed: preferred walking speed range, m/s. accel: acceleration limit range, m/s².
        delay: reaction delay range, s. threshold: commit threshold range.
        gain: evidence gain range, 1/s (drawn log-uniformly). bias_sd: sd of the side lean,
        log-odds. switch: the switcher's switch distance range, m.
        look_ahead: how far ahead they foresee the stick's sweep, s (committed.look_ahead).
        give_way: how long a robot that will not give way keeps on before they take its side,
        s (committed.give_way). lean: log-odds of LEFT per metre their end starts left of the
        obstacle-goal axis, everyone's (committed.side_lean).
        step_time, step_length, sway, follow: the helmet's steps (s, m), lateral sway (m each
        side) and the share of the hands' velocity it keeps between steps, `agents.humans.gait`.

    The defaults of look_ahead, give_way, lean, step_time and follow are the calibration's fit
    to the paper's IC-MPC and Vanilla-MPC figures (`bench/calibrate.py`, `docs/calibration.md`);
    the other ranges are the ones the model of each behaviour documents.
    """

    seed: int = 0
    p_committed: float = 0.2
    p_switcher: float = 0.1
    speed: Range = (0.5, 0.9)  # m/s
    accel: Range = (0.7, 1.5)  # m/s^2
    delay: Range = (0.2, 0.7)  # s
    threshold: Range = (0.65, 0.92)  # probability
    gain: Range = (1.5, 6.0)  # 1/s, log-uniform
    bias_sd: float = 0.7  # log-odds
    switch: Range = (0.8, 1.3)  # m
    look_ahead: Range = (1.5, 2.5)  # s
    give_way: Range = (0.5, 2.5)  # s
    lean: float = 3.0  # 1/m, log-odds per metre
    step_time: Range = (0.6, 0.9)  # s
    step_length: Range = (0.3, 0.45)  # m
    sway: Range = (0.02, 0.035)  # m
    follow: Range = (0.25, 0.65)  # fraction

    def __post_init__(self) -> None:
        shares = (self.p_committed, self.p_switcher)
        if any(not 0.0 <= p <= 1.0 for p in shares) or self.p_committed + self.p_switcher > 1.0:
            raise ValueError(
                "p_committed, p_switcher: expected shares in [0, 1] with p_committed + "
                "p_switcher <= 1"
            )
        for name in RANGES:
            lo, hi = getattr(self, name)
            if not 0.0 < lo <= hi:
                raise ValueError(f"{name}: expected 0 < low <= high, got {(lo, hi)}")
        if not self.bias_sd >= 0.0:
            raise ValueError(f"bias_sd: expected a number >= 0, got {self.bias_sd}")


RANGES = (
    "speed",
    "accel",
    "delay",
    "threshold",
    "gain",
    "switch",
    "look_ahead",
    "give_way",
    "step_time",
    "step_length",
    "sway",
    "follow",
)


@dataclass(frozen=True, slots=True)
class Participant:
    """One drawn participant: decision style and every parameter (recorded in meta.json)."""

    index: int | None
    kind: str  # "responsive", "committed" or "switcher"
    walk: CommittedConfig
    gait: GaitConfig
    responsive: ResponsiveConfig | None = None
    switcher: SwitcherConfig | None = None


@dataclass(frozen=True, slots=True)
class Bases:
    """The settings every participant starts from; `draw` replaces only the drawn traits."""

    committed: CommittedConfig = field(default_factory=CommittedConfig)
    responsive: ResponsiveConfig = field(default_factory=ResponsiveConfig)
    switcher: SwitcherConfig = field(default_factory=SwitcherConfig)
    gait: GaitConfig = field(default_factory=GaitConfig)


_WALK = "population.speed, accel, look_ahead and give_way (other walk settings: committed.KEY)"
# section -> {drawn field: the population.* range(s) it is drawn from}
DRAWN: dict[str, dict[str, str]] = {
    "committed": {
        "preferred_speed": "population.speed",
        "max_accel": "population.accel",
        "look_ahead": "population.look_ahead",
        "give_way": "population.give_way",
        "side_lean": "population.lean",
    },
    "responsive": {
        "reaction_delay": "population.delay",
        "threshold": "population.threshold",
        "gain": "population.gain",
        "bias": "population.bias_sd",
        "walk": _WALK,
    },
    "switcher": {"switch_distance": "population.switch", "walk": _WALK},
    "gait": {
        "step_time": "population.step_time",
        "step_length": "population.step_length",
        "sway": "population.sway",
        "follow": "population.follow",
    },
}


def bases_from(overrides: Mapping[str, Mapping[str, Any]]) -> Bases:
    """The base settings with the committed/responsive/switcher/gait overrides applied.

    Raises:
        ConfigError: an override of a trait the population draws (naming the range to set
            instead), an unknown setting or a bad value.
    """
    for section, drawn in DRAWN.items():
        for key in overrides.get(section) or {}:
            if key in drawn:
                raise ConfigError(
                    f"{section}.{key}: drawn for each participant of the population from "
                    f"{drawn[key]}; set that range instead"
                )
    walk = apply_overrides(CommittedConfig(), overrides.get("committed"), "committed")
    return Bases(
        committed=walk,
        responsive=apply_overrides(
            ResponsiveConfig(walk=walk), overrides.get("responsive"), "responsive"
        ),
        switcher=apply_overrides(SwitcherConfig(walk=walk), overrides.get("switcher"), "switcher"),
        gait=apply_overrides(GaitConfig(), overrides.get("gait"), "gait"),
    )


def _u(rng: np.random.Generator, lo_hi: Range) -> float:
    lo, hi = lo_hi
    return float(lo + (hi - lo) * rng.random())


BLOCK = 10  # participants per quota block


def _quota(cfg: PopulationConfig, index: int) -> str:
    """Decision style of participant `index` by quota: in every block of `BLOCK` consecutive
    participants the styles come in the configured shares (largest remainder rounding), in an
    order shuffled from SeedSequence([seed, block])."""
    block, slot = divmod(index, BLOCK)
    rng = np.random.default_rng(np.random.SeedSequence([cfg.seed, block, 1]))
    shares = {"committed": cfg.p_committed, "switcher": cfg.p_switcher}
    shares["responsive"] = 1.0 - cfg.p_committed - cfg.p_switcher
    counts = {k: int(math.floor(v * BLOCK)) for k, v in shares.items()}
    for k in sorted(shares, key=lambda k: -(shares[k] * BLOCK - counts[k]))[
        : BLOCK - sum(counts.values())
    ]:
        counts[k] += 1
    styles = [k for k in ("responsive", "committed", "switcher") for _ in range(counts[k])]
    return styles[int(rng.permutation(BLOCK)[slot])]


def draw(
    cfg: PopulationConfig,
    rng: np.random.Generator,
    index: int | None = None,
    bases: Bases | None = None,
) -> Participant:
    """Draw one participant. With an index, the decision style follows the quotas of `_quota`
    (every full block of 10 participants holds 7 responsive, 2 committed and 1 switcher, by
    default); without one it is drawn from `rng`. The continuous traits are drawn from `rng`
    in a fixed order, whatever the style, so changing a share does not reshuffle them. Every
    setting not drawn comes from `bases` (default: the class defaults)."""
    b = bases if bases is not None else Bases()
    style = float(rng.random())
    speed, accel = _u(rng, cfg.speed), _u(rng, cfg.accel)
    delay, threshold = _u(rng, cfg.delay), _u(rng, cfg.threshold)
    lo, hi = cfg.gain
    gain = math.exp(_u(rng, (math.log(lo), math.log(hi))))
    bias = float(cfg.bias_sd * rng.standard_normal())
    switch = _u(rng, cfg.switch)
    look, patience = _u(rng, cfg.look_ahead), _u(rng, cfg.give_way)
    gait = replace(
        b.gait,
        step_time=_u(rng, cfg.step_time),
        step_length=_u(rng, cfg.step_length),
        sway=_u(rng, cfg.sway),
        follow=_u(rng, cfg.follow),
    )
    walk = replace(
        b.committed,
        preferred_speed=speed,
        max_accel=accel,
        look_ahead=look,
        give_way=patience,
        side_lean=cfg.lean,
    )
    if index is not None:
        kind = _quota(cfg, index)
    else:
        kind = "responsive"
        if style < cfg.p_committed + cfg.p_switcher:
            kind = "committed" if style < cfg.p_committed else "switcher"
    return Participant(
        index=index,
        kind=kind,
        walk=walk,
        gait=gait,
        responsive=replace(
            b.responsive, reaction_delay=delay, threshold=threshold, gain=gain, bias=bias, walk=walk
        )
        if kind == "responsive"
        else None,
        switcher=replace(b.switcher, switch_distance=switch, walk=walk)
        if kind == "switcher"
        else None,
    )
