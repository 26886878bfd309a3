"""Shared fixtures for the scene tests: the catalogue, the house library and one physics client."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from langbench.scenes import House, house_library
from langbench.scenes.physics import PhysicsWorld
from langbench.world import Catalogue, load_catalogue


@pytest.fixture(scope="session")
def catalogue() -> Catalogue:
    return load_catalogue()


@pytest.fixture(scope="session")
def houses(catalogue: Catalogue) -> tuple[House, ...]:
    return house_library(catalogue)


@pytest.fixture(scope="session")
def physics() -> Iterator[PhysicsWorld]:
    world = PhysicsWorld()
    yield world
    world.close()
