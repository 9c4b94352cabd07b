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
`describe(cfg)` is the population in words, as a study's report prints it. The distributions
and the draw of one participant are `agents.humans.traits`'s (`PopulationConfig`, `draw`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from agents.config import apply_overrides
from agents.humans.committed import CommittedHuman
from agents.humans.gait import HeadMotion
from agents.humans.responsive import ResponsivePerson
from agents.humans.switcher import SwitcherPerson
from agents.humans.traits import (
    Bases,
    Participant,
    PopulationConfig,
    Range,
    bases_from,
    draw,
)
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


def _r(lo_hi: Range, digits: int = 2) -> str:
    return f"{lo_hi[0]:.{digits}g}-{lo_hi[1]:.{digits}g}"


def describe(cfg: PopulationConfig) -> str:
    """The population `cfg` in words (markdown), for a study's report."""
    resp = 100 - round(100 * (cfg.p_committed + cfg.p_switcher))
    return f"""\
Each simulated participant is drawn once from the study seed and their index
(`agents/humans/traits.py`):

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
