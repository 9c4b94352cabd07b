"""`population[:K]`: simulated participants with traits drawn from seeded distributions.

`population:K` is participant K of the population seeded by `population.seed` (default 0; a
simulated study sets it to the study's seed): the traits are drawn once from
`SeedSequence([seed, K])`, so participant K is the same person in every trial and every
condition, and a different K is a different person. Plain `population` draws a new
participant from the episode's generator at every reset. Per-trial choices (the side a
committed person takes, the switcher's first side) still come from the episode's generator,
so one participant does not do exactly the same in every trial. Every other setting comes from
`--set committed.KEY=V` (the walk), `responsive.`, `switcher.` and `gait.` (the helmet);
setting a trait the population draws (say committed.preferred_speed) is an error that names
the `population.*` range to set instead.

The default ranges are the ones `bench/calibrate.py` fitted to the paper's IC-MPC and
Vanilla-MPC figures (its report says which figures were fitted and which predicted);
`describe(cfg)` is the population in words, as a study's report prints it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from agents.config import ConfigError, apply_overrides
from agents.humans.committed import CommittedConfig, CommittedHuman
from agents.humans.gait import GaitConfig, HeadMotion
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
    "describe",
    "draw",
    "make_population",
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


def _r(lo_hi: Range, digits: int = 2) -> str:
    return f"{lo_hi[0]:.{digits}g}-{lo_hi[1]:.{digits}g}"


def describe(cfg: PopulationConfig) -> str:
    """The population `cfg` in words (markdown), for a study's report."""
    resp = 100 - round(100 * (cfg.p_committed + cfg.p_switcher))
    return f"""\
Each simulated participant is drawn once from the study seed and their index
(`agents/humans/population.py`):

* decision style (by quota: each block of 10 consecutive participants holds exactly these
  shares, in a seeded order): {resp} % **responsive** (no side of their own; they read the
  robot's heading and the stick's lateral motion, with a reaction delay of {_r(cfg.delay)} s, a
  commit threshold of {_r(cfg.threshold)}, an evidence gain of {_r(cfg.gain)} /s (log-uniform)
  and a mild side lean, log-odds N(0, {cfg.bias_sd:g})), {round(100 * cfg.p_committed)} %
  **committed** (take a side at random each trial), {round(100 * cfg.p_switcher)} %
  **switchers** (take a side, change their mind {_r(cfg.switch)} m before the obstacle);
* foresight (everyone): they keep the stick and their body off the box by looking
  {_r(cfg.look_ahead)} s ahead (slowing, stopping or swinging their end round the wrist), and
  take the robot's side once it has kept on past the box on the other side for
  {_r(cfg.give_way)} s (it will not give way);
* walking: preferred speed {_r(cfg.speed)} m/s, acceleration limit {_r(cfg.accel)} m/s²;
* the helmet, which motion capture tracks: steps of {_r(cfg.step_time)} s, and of up to
  {_r(cfg.step_length)} m with a pause between them while the robot is slow (the trunk
  leaning on with {_r(cfg.follow)} of the hands' velocity), swaying
  {_r((100 * cfg.sway[0], 100 * cfg.sway[1]))} cm to each side (`agents/humans/gait.py`).

Why this mix: IC-MPC is built for a partner who reads its motion (the responsive majority), but
a real sample also holds people with a mind of their own (committed) and people who change plans
(switchers); everyone, as people carrying a stick do, keeps it off the box and in the end goes
along with a robot that will not give way, which is how the study's Vanilla-MPC still
succeeded most of the time. The step-and-pause of the head is what the paper reports its
participants did with a robot slower than walking, and it is what the study's acceleration
measured. Within a participant both conditions meet the same traits and, trial by trial, the
same random draws (common random numbers), so the paired tests compare the robots alone."""


DESCRIPTION = describe(PopulationConfig())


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


def build(p: Participant) -> HumanInput:
    """The person a participant is (with their helmet)."""
    head = HeadMotion(p.gait)
    if p.kind == "committed":
        return CommittedHuman("random", p.walk, head=head)
    if p.kind == "switcher":
        return SwitcherPerson(p.switcher, head)
    return ResponsivePerson(p.responsive, head)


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

    @property
    def head(self) -> HeadMotion | None:
        """The participant's helmet (None before the first draw of plain `population`)."""
        return getattr(self.person, "head", None)

    def read(self, obs: Observation) -> HumanCommand:
        """The participant's walking velocity."""
        assert self.person is not None, "PopulationPerson.read() before reset()"
        return self.person.read(obs)


def make_population(
    variant: str | None, overrides: Mapping[str, Mapping[str, Any]]
) -> PopulationPerson:
    """Registry factory: `population` (a new participant each trial) or `population:K`.

    Raises:
        ConfigError: a bad `population.*` setting, or a committed/responsive/switcher/gait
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
