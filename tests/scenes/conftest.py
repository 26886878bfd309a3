"""Shared fixtures for the scene tests: the catalogue, the house library, one physics client and staged scenes."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from langbench.episodes import read_shard
from langbench.scenes import House, house_library
from langbench.scenes.furniture import design
from langbench.scenes.geometry import yaw_quaternion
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


@dataclass(frozen=True)
class Placed:
    id: str
    category: str
    receptacle: str
    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]


@pytest.fixture
def stage(small_train: Path, catalogue: Catalogue) -> Callable[..., tuple[list[Any], list[Any]]]:
    """stage(receptacle, region, categories, spread=0.8): the receptacles of a generated episode, and `categories`
    side by side on `region` of `receptacle` (turned with it, ids shown_<category>_<k>) over `spread` of its width."""
    def build(receptacle: str, region: str, categories: tuple[str, ...], spread: float = 0.8) -> tuple[list[Any], list[Any]]:
        episode = next(e for e in read_shard(sorted(small_train.glob("*.jsonl.gz"))[0]) if receptacle in {r.name for r in e.receptacles})
        r = next(r for r in episode.receptacles if r.name == receptacle)
        support = next(s for s in design(catalogue.receptacles[receptacle]).regions if s.name == region)
        cos, sin = math.cos(r.yaw), math.sin(r.yaw)
        turn = yaw_quaternion(r.yaw)
        placed = []
        for k, category in enumerate(categories):
            x = support.cx + (k - (len(categories) - 1) / 2) * spread * support.half_x * (2 / max(len(categories) - 1, 2))
            y, z = support.cy, support.z + catalogue.categories[category].size[2] / 2
            world = (r.position[0] + cos * x - sin * y, r.position[1] + sin * x + cos * y, r.position[2] + z)
            placed.append(Placed(f"shown_{category}_{k}", category, receptacle, world, turn))
        others = [o for o in episode.objects if o.receptacle != receptacle]
        return list(episode.receptacles), [*placed, *others]
    return build
