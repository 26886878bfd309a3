"""Settling many scenes side by side gives exactly the floats each gives alone, so batching is invisible."""

from __future__ import annotations

import numpy as np

from langbench.scenes import House
from langbench.scenes.physics import SCENES_PER_WORLD, BodySpec, PhysicsWorld
from langbench.scenes.placement import propose
from langbench.world import Catalogue


def _bodies(house: House, catalogue: Catalogue, physics: PhysicsWorld, seed: int) -> list[BodySpec]:
    proposals = propose(house, catalogue, [], catalogue.training_categories, 30, np.random.default_rng(seed), physics.shapes(catalogue))
    return [BodySpec(p.category, p.receptacle, p.position, p.orientation) for p in proposals]


def test_scenes_settled_together_match_each_settled_alone(houses: tuple[House, ...], catalogue: Catalogue, physics: PhysicsWorld) -> None:
    scenes = [(houses[seed % 4], _bodies(houses[seed % 4], catalogue, physics, seed)) for seed in range(SCENES_PER_WORLD + 3)]
    scenes.insert(2, scenes[0])  # the same objects at the same spots in one world: they must not meet
    together = physics.settle_many(catalogue, scenes)
    alone = [physics.settle(house, catalogue, bodies) for house, bodies in scenes]
    assert together == alone  # exact floats: drift, tilt and speed are not rounded
    assert together[2] == together[0]
    assert all(len(results) == len(bodies) for results, (_, bodies) in zip(together, scenes))
