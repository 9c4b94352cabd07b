"""Pose sources by URL: `natnet://SERVER[:PORT][?options]` opens the OptiTrack NatNet client;
`--human tracked:URL` walks the simulated person at a tracked person's velocity.

Kept apart from `agents.stretch.mocap` (the sources' protocol and the tracked bodies), which
the clients build on, so that neither imports the other back.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from agents.stretch.clock import Clock, MonotonicClock
from agents.stretch.mocap import MocapConfig, MocapUrlError, PoseSource, TrackedPerson

__all__ = ["make_tracked", "open_source"]


def open_source(url: str, config: MocapConfig, clock: Clock | None = None) -> PoseSource:
    """The pose source named by `url` (`natnet://SERVER[:PORT][?options]`)."""
    scheme = url.partition("://")[0]
    if scheme == "natnet":
        from agents.stretch.natnet import NatNetSource

        return NatNetSource(url, config, clock or MonotonicClock())
    raise MocapUrlError(f"{url!r}: expected natnet://SERVER[:PORT][?local=IP&mode=unicast]")


def make_tracked(variant: str | None, overrides: Mapping[str, Mapping[str, Any]]) -> TrackedPerson:
    """Registry factory: `--human tracked:natnet://SERVER`."""
    from agents.config import apply_overrides

    if not variant:
        raise MocapUrlError("--human tracked: expected tracked:natnet://SERVER[:PORT]")
    config = apply_overrides(MocapConfig(), overrides.get("mocap"), "mocap")
    return TrackedPerson(open_source(variant, config), config.human_body)
