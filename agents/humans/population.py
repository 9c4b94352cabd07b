"""`population[:K]`: simulated participants with traits drawn from seeded distributions.

`population:K` is participant K of the population seeded by `population.seed` (default 0; a
simulated study sets it to the study's seed): the traits are drawn once from
`SeedSequence([seed, K])`, so participant K is the same person in every trial and every
condition, and a different K is a different person. Plain `population` draws a new
participant from the episode's generator at every reset. Per-trial choices (the side a
committed person takes, the switcher's first side, the gait's step durations) still come from
the episode's generator, so one participant does not do exactly the same in every trial.
Every other setting comes from `--set committed.KEY=V` (the walk), `responsive.`, `switcher.`
and `hesitant.`; setting a trait the population draws (say committed.preferred_speed) is an
error that names the `population.*` range to set instead.

DESCRIPTION below is the population used by `main.py study --human population`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from agents.config import ConfigError, apply_overrides
from agents.humans.committed import CommittedConfig, CommittedHuman
from agents.humans.hesitant import HesitantConfig, HesitantPerson
from agents.humans.responsive import ResponsiveConfig, ResponsivePerson
from agents.humans.switcher import SwitcherConfig, SwitcherPerson
from agents.protocols import HumanInput
from agents.registry import UnknownNameError
from agents.types import HumanCommand, Observation

if TYPE_CHECKING:
    from scenes.model import Scene

__all__ = [
    "DESCRIPTION",
    "Bases",
    "Participant",
    "PopulationConfig",
    "PopulationPerson",
    "draw",
    "make_population",
]

DESCRIPTION = """\
Each simulated participant is drawn once from the study seed and their index
(`agents/humans/population.py`):

* decision style (by quota: each block of 10 consecutive participants holds exactly these
  shares, in a seeded order): 70 % **responsive** (no side of their own; they read the
  robot's heading and the stick's lateral motion, with a reaction delay of 0.2-0.7 s, a commit
  threshold of 0.65-0.92, an evidence gain of 1.5-6 /s (log-uniform) and a mild side lean,
  log-odds N(0, 0.7)), 20 % **committed** (take a side at random each trial and keep it
  whatever the robot does), 10 % **switchers** (take a side, change their mind 0.8-1.3 m
  before the obstacle);
* gait (by quota as well): half of them walk in **steps and pauses** (step 0.4-1.0 s, pause
  0.3-0.8 s), as the study observed with a robot slower than walking; the others walk
  steadily;
* walking: preferred speed 0.5-0.9 m/s, acceleration limit 0.7-1.5 m/s².

Why this mix: IC-MPC is built for a partner who reads its motion (the responsive majority), but
a real sample also holds people with a mind of their own (committed) and people who change plans
(switchers), where a robot that only talks and never listens would fail; the step-and-pause gait
is what the paper reports its participants did, and it is what makes the person's acceleration
realistic. Within a participant both conditions meet the same traits and, trial by trial, the
same random draws (common random numbers), so the paired tests compare the robots alone."""


@dataclass(frozen=True, slots=True)
class PopulationConfig:
    """The population's distributions (`--set population.KEY=VALUE`). Ranges are uniform.

    Attributes:
        seed: the population's seed; participant K is drawn from SeedSequence([seed, K]).
        p_committed, p_switcher: shares of those decision styles (the rest are responsive).
        p_hesitant: share of participants with the step-and-pause gait.
        speed: preferred walking speed range, m/s. accel: acceleration limit range, m/s².
        delay: reaction delay range, s. threshold: commit threshold range.
        gain: evidence gain range, 1/s (drawn log-uniformly). bias_sd: sd of the side lean,
        log-odds. switch: the switcher's switch distance range, m.
        step, pause: step and pause duration ranges, s.
    """

    seed: int = 0
    p_committed: float = 0.2
    p_switcher: float = 0.1
    p_hesitant: float = 0.5
    speed: tuple[float, float] = (0.5, 0.9)  # m/s
    accel: tuple[float, float] = (0.7, 1.5)  # m/s^2
    delay: tuple[float, float] = (0.2, 0.7)  # s
    threshold: tuple[float, float] = (0.65, 0.92)  # probability
    gain: tuple[float, float] = (1.5, 6.0)  # 1/s, log-uniform
    bias_sd: float = 0.7  # log-odds
    switch: tuple[float, float] = (0.8, 1.3)  # m
    step: tuple[float, float] = (0.4, 1.0)  # s
    pause: tuple[float, float] = (0.3, 0.8)  # s

    def __post_init__(self) -> None:
        shares = (self.p_committed, self.p_switcher, self.p_hesitant)
        if any(not 0.0 <= p <= 1.0 for p in shares) or self.p_committed + self.p_switcher > 1.0:
            raise ValueError(
                "p_committed, p_switcher, p_hesitant: expected shares in [0, 1] "
                "with p_committed + p_switcher <= 1"
            )
        for name in ("speed", "accel", "delay", "threshold", "gain", "switch", "step", "pause"):
            lo, hi = getattr(self, name)
            if not 0.0 < lo <= hi:
                raise ValueError(f"{name}: expected 0 < low <= high, got {(lo, hi)}")


@dataclass(frozen=True, slots=True)
class Participant:
    """One drawn participant: decision style, gait and every parameter (recorded in meta.json)."""

    index: int | None
    kind: str  # "responsive", "committed" or "switcher"
    hesitant: bool
    walk: CommittedConfig
    responsive: ResponsiveConfig | None = None
    switcher: SwitcherConfig | None = None
    gait: HesitantConfig | None = None


@dataclass(frozen=True, slots=True)
class Bases:
    """The settings every participant starts from; `draw` replaces only the drawn traits."""

    committed: CommittedConfig = field(default_factory=CommittedConfig)
    responsive: ResponsiveConfig = field(default_factory=ResponsiveConfig)
    switcher: SwitcherConfig = field(default_factory=SwitcherConfig)
    hesitant: HesitantConfig = field(default_factory=HesitantConfig)


_WALK = "population.speed and population.accel (other walk settings: committed.KEY)"
# section -> {drawn field: the population.* range(s) it is drawn from}
DRAWN: dict[str, dict[str, str]] = {
    "committed": {"preferred_speed": "population.speed", "max_accel": "population.accel"},
    "responsive": {
        "reaction_delay": "population.delay",
        "threshold": "population.threshold",
        "gain": "population.gain",
        "bias": "population.bias_sd",
        "walk": _WALK,
    },
    "switcher": {"switch_distance": "population.switch", "walk": _WALK},
    "hesitant": {"step_time": "population.step", "pause_time": "population.pause"},
}


def bases_from(overrides: Mapping[str, Mapping[str, Any]]) -> Bases:
    """The base settings with the committed/responsive/switcher/hesitant overrides applied.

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
        hesitant=apply_overrides(HesitantConfig(), overrides.get("hesitant"), "hesitant"),
    )


def _u(rng: np.random.Generator, lo_hi: tuple[float, float]) -> float:
    lo, hi = lo_hi
    return float(lo + (hi - lo) * rng.random())


BLOCK = 10  # participants per quota block


def _quota(cfg: PopulationConfig, index: int) -> tuple[str, bool]:
    """Decision style and gait of participant `index` by quota: in every block of `BLOCK`
    consecutive participants the styles and gaits come in the configured shares (largest
    remainder rounding), in an order shuffled from SeedSequence([seed, block])."""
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
    n_hesitant = int(round(cfg.p_hesitant * BLOCK))
    gaits = [True] * n_hesitant + [False] * (BLOCK - n_hesitant)
    return styles[int(rng.permutation(BLOCK)[slot])], gaits[int(rng.permutation(BLOCK)[slot])]


def draw(
    cfg: PopulationConfig,
    rng: np.random.Generator,
    index: int | None = None,
    bases: Bases | None = None,
) -> Participant:
    """Draw one participant. With an index, decision style and gait follow the quotas of
    `_quota` (every full block of 10 participants holds 7 responsive, 2 committed and 1
    switcher, 5 of each gait, by default); without one they are drawn from `rng`. The
    continuous traits are drawn from `rng` in a fixed order, whatever the style, so changing a
    share does not reshuffle them. Every setting not drawn comes from `bases` (default: the
    class defaults)."""
    b = bases if bases is not None else Bases()
    style, gait_u = float(rng.random()), float(rng.random())
    speed = _u(rng, cfg.speed)
    walk = replace(b.committed, preferred_speed=speed, max_accel=_u(rng, cfg.accel))
    delay, threshold = _u(rng, cfg.delay), _u(rng, cfg.threshold)
    lo, hi = cfg.gain
    gain = math.exp(_u(rng, (math.log(lo), math.log(hi))))
    bias = float(cfg.bias_sd * rng.standard_normal())
    switch = _u(rng, cfg.switch)
    step, pause = _u(rng, cfg.step), _u(rng, cfg.pause)
    if index is not None:
        kind, hesitant = _quota(cfg, index)
    else:
        kind = "responsive"
        if style < cfg.p_committed + cfg.p_switcher:
            kind = "committed" if style < cfg.p_committed else "switcher"
        hesitant = gait_u < cfg.p_hesitant
    return Participant(
        index=index,
        kind=kind,
        hesitant=hesitant,
        walk=walk,
        responsive=replace(
            b.responsive, reaction_delay=delay, threshold=threshold, gain=gain, bias=bias, walk=walk
        )
        if kind == "responsive"
        else None,
        switcher=replace(b.switcher, switch_distance=switch, walk=walk)
        if kind == "switcher"
        else None,
        gait=replace(b.hesitant, step_time=step, pause_time=pause) if hesitant else None,
    )


def build(p: Participant) -> HumanInput:
    """The person a participant is."""
    person: HumanInput
    if p.kind == "committed":
        person = CommittedHuman("random", p.walk)
    elif p.kind == "switcher":
        person = SwitcherPerson(p.switcher)
    else:
        person = ResponsivePerson(p.responsive)
    return HesitantPerson(person, p.gait) if p.hesitant else person


def participant_rng(seed: int, index: int) -> np.random.Generator:
    """The generator participant `index` of the population `seed` is drawn from."""
    return np.random.default_rng(np.random.SeedSequence([seed, index]))


class PopulationPerson:
    """HumanInput: a drawn participant (fixed, or drawn anew at each reset)."""

    def __init__(
        self, cfg: PopulationConfig, index: int | None = None, bases: Bases | None = None
    ) -> None:
        self.population = cfg
        self.bases = bases if bases is not None else Bases()
        self.index = index
        self.participant: Participant | None = None
        self.person: HumanInput | None = None
        self.name = "population" if index is None else f"population:{index}"
        if index is not None:
            self.participant = draw(cfg, participant_rng(cfg.seed, index), index, self.bases)
            self.person = build(self.participant)

    @property
    def config(self) -> Participant | PopulationConfig:
        """What meta.json records: the participant when drawn, else the population."""
        return self.participant if self.participant is not None else self.population

    def reset(self, scene: Scene, start: str, rng: np.random.Generator) -> None:
        """Reset the participant (`population` without an index: draw a new one first)."""
        draw_rng, person_rng = rng.spawn(2)
        if self.index is None:
            self.participant = draw(self.population, draw_rng, bases=self.bases)
            self.person = build(self.participant)
        assert self.person is not None
        self.person.reset(scene, start, person_rng)

    def read(self, obs: Observation) -> HumanCommand:
        """The participant's walking velocity."""
        assert self.person is not None, "PopulationPerson.read() before reset()"
        return self.person.read(obs)


def make_population(
    variant: str | None, overrides: Mapping[str, Mapping[str, Any]]
) -> PopulationPerson:
    """Registry factory: `population` (a new participant each trial) or `population:K`.

    Raises:
        ConfigError: a bad `population.*` setting, or a committed/responsive/switcher/hesitant
            override of a trait the population draws (see `bases_from`).
    """
    cfg = apply_overrides(PopulationConfig(), overrides.get("population"), "population")
    bases = bases_from(overrides)
    if variant is None:
        return PopulationPerson(cfg, bases=bases)
    try:
        index = int(variant)
        if index < 0:
            raise ValueError
    except ValueError:
        raise UnknownNameError(
            f"unknown person 'population:{variant}'; expected population or population:K "
            "with K a participant number >= 0"
        ) from None
    return PopulationPerson(cfg, index, bases)
