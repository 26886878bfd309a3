"""A house view with neighbours made by the tests, so spatial grounding does not depend on the house engine."""

from __future__ import annotations

import pytest

from langbench.grounding import GroundingContext
from langbench.world import load_catalogue

# One wall of the kitchen, left to right as seen from the room; the living room along another wall.
KITCHEN = ("fridge", "left_counter", "sink", "right_counter", "left_drawer", "right_drawer")
LIVING = ("sofa", "tv_stand", "black_table", "brown_table", "chair")


def wall_neighbours(*walls: tuple[str, ...]) -> dict[str, tuple[str | None, str | None]]:
    neighbours: dict[str, tuple[str | None, str | None]] = {}
    for run in walls:
        for i, name in enumerate(run):
            neighbours[name] = (run[i - 1] if i else None, run[i + 1] if i + 1 < len(run) else None)
    return neighbours


@pytest.fixture(scope="session")
def catalogue():  # type: ignore[no-untyped-def]
    return load_catalogue()


@pytest.fixture(scope="session")
def context(catalogue) -> GroundingContext:  # type: ignore[no-untyped-def]
    return GroundingContext(tuple(catalogue.receptacles), wall_neighbours(KITCHEN, LIVING))
