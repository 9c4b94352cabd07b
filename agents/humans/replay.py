"""`replay:RUN_DIR`: a person who gives exactly the commands a recorded person gave.

The recorder writes the person's commands at full precision, one per tick (`h` in
ticks.jsonl). `ReplayPerson.read(obs)` returns the command recorded at the tick whose time is
`obs.t` (matched to the nearest recorded tick within half a tick), whatever the observation;
before the first and after the last recorded command it stands still. Its helmet moves over
the replayed body as the recorded person's did (`meta.json` human.head, `agents.humans.gait`).
Re-simulating a
recording with this person, the same scene, start, seed and robot configuration reproduces the
trial tick by tick (`python main.py check RUN_DIR`); a different robot shows what that robot
would have done with the same person's steps (who then no longer reacts to it).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from agents.humans.gait import GaitConfig, HeadMotion
from agents.recording import RecordingError, read_meta, read_tick_rows
from agents.types import HumanCommand, Observation

if TYPE_CHECKING:
    from scenes.model import Scene


class ReplayError(RecordingError):
    """A run directory whose commands cannot be replayed (names the file and line)."""


@dataclass(frozen=True)
class ReplayConfig:
    """Attributes:
    run_dir: the recorded run directory whose person is replayed.
    """

    run_dir: str


def read_commands(run_dir: str | Path) -> tuple[np.ndarray, list[tuple[float, float]]]:
    """Tick times `(n,)` (s) and the person's commands [(vx, vy) m/s] of a recording.

    The terminal tick (the one carrying the outcome) is left out: it is the state at the
    outcome, not a command the person gave.
    """
    path = Path(run_dir) / "ticks.jsonl"
    times: list[float] = []
    cmds: list[tuple[float, float]] = []
    try:
        rows = read_tick_rows(run_dir)
    except RecordingError as exc:
        raise ReplayError(str(exc)) from None
    for n, row in enumerate(rows, 1):
        if "outcome" in row:
            continue
        try:
            h = row["h"]
            times.append(float(row["t"]))
            cmds.append((float(h[0]), float(h[1])))
        except (KeyError, TypeError, ValueError, IndexError):
            raise ReplayError(f"{path}: tick {n}: h: expected the person's [vx, vy]") from None
    if not cmds:
        raise ReplayError(f"{path}: expected at least one tick of the person's commands")
    return np.asarray(times, dtype=float), cmds


def recorded_head(run_dir: str | Path) -> HeadMotion | None:
    """The helmet of the recorded person (`meta.json` human.head), or None for a recording
    whose person had none: the marker moves with the replayed body as it did then."""
    head = (read_meta(run_dir).get("human") or {}).get("head")
    if not isinstance(head, dict):
        return None
    try:
        return HeadMotion(GaitConfig(**head))
    except (TypeError, ValueError) as exc:
        raise ReplayError(f"{Path(run_dir) / 'meta.json'}: human.head: {exc}") from None


class ReplayPerson:
    """HumanInput replaying a recorded person's commands by tick time."""

    name = "replay"

    def __init__(self, config: ReplayConfig) -> None:
        self.config = config
        self.times, self.commands = read_commands(config.run_dir)
        self.head = recorded_head(config.run_dir)
        dt = np.diff(self.times)
        self._half_tick = 0.5 * float(np.median(dt)) if dt.size else 1.0
        self._next = 0

    def reset(self, scene: Scene, start: str, rng: np.random.Generator) -> None:
        """Rewind to the first command; the generator is not used."""
        self._next = 0

    def read(self, obs: Observation) -> HumanCommand:
        """The command recorded at the tick of `obs.t`; (0, 0) outside the recording."""
        i = self._next
        n = len(self.times)
        if not (i < n and abs(self.times[i] - obs.t) <= self._half_tick):
            i = int(np.searchsorted(self.times, obs.t - self._half_tick))
        if i >= n or abs(self.times[i] - obs.t) > self._half_tick:
            return HumanCommand(0.0, 0.0)
        self._next = i + 1
        vx, vy = self.commands[i]
        return HumanCommand(vx, vy)


def make_replay(variant: str | None, overrides: Mapping[str, Mapping[str, Any]]) -> ReplayPerson:
    """Registry factory: `replay:RUN_DIR`."""
    from agents.config import ConfigError

    if not variant:
        raise ConfigError(
            "replay: expected the run directory to replay, e.g. replay:recordings/RUN"
        )
    return ReplayPerson(ReplayConfig(run_dir=variant))
