"""What grounding may know of the house chosen for an episode, passed in as plain data."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field


@dataclass(frozen=True, slots=True)
class GroundingContext:
    """The receptacles of the house and, for each, its (left, right) neighbours as seen facing it.

    `neighbours` comes from the house geometry (scenes/); None marks a corner or a missing neighbour.
    """

    receptacles: tuple[str, ...]
    neighbours: Mapping[str, tuple[str | None, str | None]] = field(default_factory=dict)
