"""Where the VRNN tests find the authors' checkpoint and the worked examples.

The data lives beside the repository, in `../shared/data/vrnn/` (never inside it: the
checkpoint and anything converted from it stay out of the repository). A checkout elsewhere
(a git worktree) points at the folder with `COTRANSPORT_VRNN_DATA`. Tests that need a file
skip, saying where they looked, when it is absent.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

DATA = Path(
    os.environ.get("COTRANSPORT_VRNN_DATA") or Path(__file__).parents[1].parent / "shared/data/vrnn"
)
CHECKPOINT = DATA / "model.ckpt"


def need(name: str) -> Path:
    """The path of `name` in the VRNN data folder, or skip the test saying where it looked."""
    path = DATA / name
    if not path.is_file():
        pytest.skip(
            f"{path} not found: the VRNN data sits in ../shared/data/vrnn/ beside the "
            "repository (or set COTRANSPORT_VRNN_DATA to its folder)"
        )
    return path


def examples(name: str) -> dict[str, np.ndarray]:
    """The arrays of `examples_NAME.npz`, loaded into memory."""
    with np.load(need(f"examples_{name}.npz")) as f:
        return {k: f[k] for k in f.files}


def vrnn_overrides() -> dict[str, dict[str, str]]:
    """`--set vrnn.checkpoint=...` pointing at the data folder's checkpoint (skips if absent)."""
    return {"vrnn": {"checkpoint": str(need("model.ckpt"))}}
