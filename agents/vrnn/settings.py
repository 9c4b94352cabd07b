"""The VRNN robot's settings (`--set vrnn.KEY=VALUE`) and where its checkpoint comes from.

The checkpoint is the authors' `model.ckpt`, named by `vrnn.checkpoint` or, when that is
empty, by the environment variable `COTRANSPORT_VRNN_CHECKPOINT`. A run that builds the VRNN
reads it up front (`load_network`, once per file and precision per process); a missing,
unreadable, refused or wrong file is one `ConfigError` line saying what to download and how
to point at it. A `vrnn.checkpoint` that names a missing or wrong file is a bad value, refused
up front with every other setting (`VrnnConfig.validate`, called by
`agents.registry.check_values`) whether or not the run uses the VRNN.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from agents.config import ConfigError, apply_overrides
from agents.vrnn import reference
from agents.vrnn.checkpoint import CheckpointError
from agents.vrnn.network import Network

__all__ = [
    "DTYPES",
    "ENV_CHECKPOINT",
    "HOW_TO_GET",
    "VrnnConfig",
    "build_config",
    "checkpoint_path",
    "load_network",
]

ENV_CHECKPOINT = "COTRANSPORT_VRNN_CHECKPOINT"
RELEASE = "https://github.com/fluentrobotics/icmpc_collab_transport"
RELEASE_FILE = "src/eleyng/table-carrying-ai/model.ckpt"
HOW_TO_GET = (
    f"download {RELEASE_FILE} from the authors' release ({RELEASE}) and pass "
    f"--set vrnn.checkpoint=PATH or set {ENV_CHECKPOINT}=PATH"
)
DTYPES = ("float32", "float64")


@dataclass(frozen=True)
class VrnnConfig:
    """The VRNN robot's settings (`--set vrnn.KEY=VALUE`); defaults are the release's."""

    checkpoint: str = ""  # path of the release's model.ckpt; "" reads $COTRANSPORT_VRNN_CHECKPOINT
    dtype: str = "float32"  # the network's precision: "float32" (the release's) or "float64"
    samples: int = 100  # K, MPPI rollouts per plan
    horizon: int = 15  # T, steps per rollout (<= 30: path points 0, 3, ..., 3 (T - 1) of 90)
    dt: float = 0.25  # s, rollout step
    temperature: float = 1.0  # lambda, cost units (m)
    noise_v: float = 0.25  # Sigma_vv, (m/s)^2
    noise_omega: float = 1.0  # Sigma_ww, (rad/s)^2
    v_min: float = 0.0  # m/s
    v_max: float = 0.3  # m/s
    omega_max: float = 1.0  # rad/s, omega in [-omega_max, omega_max]
    stop_base_radius: float = 0.1  # m, stop when the base is this close to the goal
    stop_object_radius: float = 0.25  # m, or when the stick centre is this close
    show_rollouts: int = 30  # sampled rollouts copied into Decision.info

    def __post_init__(self) -> None:
        _check(self.dtype in DTYPES, "dtype", f"one of {DTYPES}", self.dtype)
        _check(self.samples >= 1, "samples", "an integer >= 1", self.samples)
        _check(
            1 <= self.horizon <= 30,
            "horizon",
            "an integer in 1..30 (the path has 90 points, 3 per step)",
            self.horizon,
        )
        for name in ("dt", "temperature", "noise_v", "noise_omega", "omega_max"):
            _check(getattr(self, name) > 0, name, "a positive number", getattr(self, name))
        _check(self.v_min <= self.v_max, "v_max", f"a speed >= v_min = {self.v_min}", self.v_max)
        _check(
            self.omega_max * self.dt < math.pi, "omega_max", "omega_max * dt < pi", self.omega_max
        )
        for name in ("stop_base_radius", "stop_object_radius", "show_rollouts"):
            _check(getattr(self, name) >= 0, name, "a number >= 0", getattr(self, name))

    def validate(self) -> None:
        """The up-front check of the command line (`agents.registry.check_values`): a named
        checkpoint must be the release's; without one nothing is read (a run that does not
        use the VRNN needs no file)."""
        if self.checkpoint.strip():
            path, source = checkpoint_path(self)
            load_network(path, self.dtype, source)


def _check(ok: bool, name: str, expected: str, got: Any) -> None:
    if not ok:
        raise ValueError(f"{name}: expected {expected}, got {got!r}")


def checkpoint_path(cfg: VrnnConfig) -> tuple[Path, str]:
    """The checkpoint the settings name (`checkpoint`, else the environment variable), and
    where the name came from for messages ("" or " (from $COTRANSPORT_VRNN_CHECKPOINT)").

    Raises:
        ConfigError: neither is set (the message says what to download and how to point at it).
    """
    text = cfg.checkpoint.strip()
    source = ""
    if not text:
        text, source = os.environ.get(ENV_CHECKPOINT, "").strip(), f" (from ${ENV_CHECKPOINT})"
    if not text:
        raise ConfigError(
            f"vrnn.checkpoint: not set; the VRNN robot needs the authors' trained "
            f"model: {HOW_TO_GET}"
        )
    return Path(text).expanduser(), source


_NETWORKS: dict[tuple[str, int, int, str], Network] = {}


def load_network(path: Path, dtype: str, source: str = "") -> Network:
    """The network of the checkpoint at `path` in `dtype`, read once per file version;
    `source` says where the path came from, for messages.

    Raises:
        ConfigError: a missing, unreadable, refused or wrong checkpoint, with `HOW_TO_GET`.
    """
    try:
        st = path.resolve().stat()
        key = (str(path.resolve()), st.st_mtime_ns, st.st_size, dtype)
        if key not in _NETWORKS:
            _NETWORKS.clear()
            _NETWORKS[key] = Network(reference.load_checkpoint(path), np.dtype(dtype))
        return _NETWORKS[key]
    except FileNotFoundError:
        why = f"{path}{source}: no such file"
    except CheckpointError as exc:
        why = f"{exc}{source}"
    except OSError as exc:
        why = f"{path}{source}: cannot read ({exc.strerror or exc})"
    raise ConfigError(f"vrnn.checkpoint: {why}; {HOW_TO_GET}")


def build_config(section: Mapping[str, Any] | None) -> VrnnConfig:
    """`VrnnConfig` with `--set vrnn.KEY=VALUE` overrides. Raises ConfigError."""
    return apply_overrides(VrnnConfig(), section, "vrnn")
