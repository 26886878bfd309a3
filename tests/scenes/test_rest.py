"""Rest poses: objects placed at them are already settled, so only scenes where objects may touch are simulated."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import trimesh

from langbench.domain import ObjectRequest
from langbench.scenes import House
from langbench.scenes.physics import BodySpec, PhysicsWorld
from langbench.scenes.placement import Proposal, propose, resting_height
from langbench.scenes.settling import CONTACT_MARGIN, SettleReason, needs_settling, settle_scenes
from langbench.scenes.recheck import FULL_SETTLE_STEPS, REST_DRIFT, REST_TILT
from langbench.scenes.rest import MIN_TIP_DEGREES, compose, compute_rest_poses, rest_poses
from langbench.world import Catalogue

SCENES = 200  # about 6,000 objects


def test_every_category_has_rest_poses_with_a_margin_and_probabilities_summing_to_one(catalogue: Catalogue, physics: PhysicsWorld) -> None:
    shapes = physics.shapes(catalogue)
    for category in catalogue.categories:
        poses = rest_poses(shapes.shape(category))
        assert poses.with_margin and all(p.tip_degrees >= MIN_TIP_DEGREES for p in poses.poses), category
        assert abs(sum(p.probability for p in poses.poses) - 1.0) < 1e-9
        assert rest_poses(shapes.shape(category)) is poses  # computed once per hull


def test_generated_scenes_are_accepted_unsimulated_and_stay_put_when_settled_fully(houses: tuple[House, ...], catalogue: Catalogue,
                                                                                   physics: PhysicsWorld) -> None:
    shapes = physics.shapes(catalogue)
    requests = [ObjectRequest("plate", "chair", 1), ObjectRequest("bowl", "chair", 1)]  # packed into the seat's corners
    scenes = []
    for seed in range(SCENES):
        house = houses[seed % len(houses)]
        chosen = requests if seed % 10 == 0 else []
        scenes.append((house, propose(house, catalogue, chosen, catalogue.training_categories, 30, np.random.default_rng(seed), shapes)))
    settlements = settle_scenes(catalogue, scenes, physics)
    assert all(s.simulated is None for s in settlements)  # no scene needed the physics engine
    for settlement, (_, proposals) in zip(settlements, scenes):  # accepted exactly as placed
        assert [(o.position, o.orientation) for o in settlement.outcome.objects] == [(p.position, p.orientation) for p in proposals]
    bodies = [(house, [BodySpec(p.category, p.receptacle, p.position, p.orientation) for p in proposals]) for house, proposals in scenes]
    results = [r for scene in physics.settle_many(catalogue, bodies, FULL_SETTLE_STEPS) for r in scene]
    assert len(results) > 25 * SCENES
    assert max(r.drift for r in results) < REST_DRIFT
    assert max(r.tilt for r in results) < REST_TILT


def _on_table(house: House, catalogue: Catalogue, physics: PhysicsWorld, category: str, along: float) -> Proposal:
    """An object at its most probable rest pose on the black table's top, `along` metres from its middle, square to it."""
    table = house.receptacles["black_table"]
    region = table.regions[0]
    rest = rest_poses(physics.shapes(catalogue).shape(category)).poses[0]
    x, y = table.to_world(region.cx + along, region.cy)
    return Proposal(f"{category}_1", category, "black_table", region.name, (round(x, 4), round(y, 4), resting_height(region.z, rest.height)),
                    table.yaw, compose(table.yaw, rest.rotation), rest.half, rest.height)


@pytest.mark.parametrize("gap, simulated", [(0.003, True), (0.008, False)])
def test_objects_that_may_touch_are_simulated_alone_and_the_rest_kept_as_placed(gap: float, simulated: bool, houses: tuple[House, ...],
                                                                                catalogue: Catalogue, physics: PhysicsWorld) -> None:
    house = houses[0]
    book = _on_table(house, catalogue, physics, "book", 0.0)
    block = _on_table(house, catalogue, physics, "block", book.half[0] + gap + rest_poses(physics.shapes(catalogue).shape("block")).poses[0].half[0])
    far = _on_table(house, catalogue, physics, "apple", -0.4)
    reason, moving = needs_settling(house, [book, block, far])
    assert (reason, moving) == ((SettleReason.CONTACT, frozenset({0, 1})) if simulated else (None, frozenset()))
    settlement = settle_scenes(catalogue, [(house, [book, block, far])], physics)[0]
    assert settlement.simulated is reason
    objects = settlement.outcome.objects
    assert (objects[2].position, objects[2].orientation) == (far.position, far.orientation)  # static or not simulated: as placed
    assert all(abs(o.position[2] - p.position[2]) < 0.002 for o, p in zip(objects, (book, block, far))) and CONTACT_MARGIN > gap / 2


def test_every_object_at_risk_moves_whatever_reason_names_the_scene(houses: tuple[House, ...], catalogue: Catalogue,
                                                                      physics: PhysicsWorld) -> None:
    house = houses[0]
    book = _on_table(house, catalogue, physics, "book", 0.0)
    block = _on_table(house, catalogue, physics, "block", book.half[0] + 0.003 + rest_poses(physics.shapes(catalogue).shape("block")).poses[0].half[0])
    far = _on_table(house, catalogue, physics, "apple", -0.4)
    lifted = dataclasses.replace(far, position=(far.position[0], far.position[1], far.position[2] + 0.05))
    assert needs_settling(house, [book, block, lifted]) == (SettleReason.OFF_REGION, frozenset({0, 1, 2}))


def test_settle_all_simulates_every_scene(houses: tuple[House, ...], catalogue: Catalogue, physics: PhysicsWorld) -> None:
    scene = propose(houses[1], catalogue, [], catalogue.training_categories, 10, np.random.default_rng(0), physics.shapes(catalogue))
    settlement = settle_scenes(catalogue, [(houses[1], scene)], physics, settle_all=True)[0]
    assert settlement.simulated is SettleReason.ALL
    assert all(abs(o.position[2] - p.position[2]) < 0.002 for o, p in zip(settlement.outcome.objects, scene))


def test_a_shape_without_a_pose_with_margin_keeps_its_likeliest_and_is_always_simulated(houses: tuple[House, ...], catalogue: Catalogue,
                                                                                          physics: PhysicsWorld) -> None:
    round_ball = trimesh.creation.icosphere(subdivisions=3, radius=0.04)  # many small facets: each tips by a few degrees
    poses = compute_rest_poses(round_ball.vertices.tolist())
    assert not poses.with_margin and len(poses.poses) == 1 and poses.poses[0].tip_degrees < MIN_TIP_DEGREES
    steady = _on_table(houses[0], catalogue, physics, "book", 0.0)
    shaky = dataclasses.replace(_on_table(houses[0], catalogue, physics, "apple", -0.4), margin=False)
    assert needs_settling(houses[0], [steady, shaky]) == (SettleReason.NO_MARGIN_POSE, frozenset({1}))


def test_open_vessels_rest_upright_and_other_objects_keep_every_stable_pose(houses: tuple[House, ...], catalogue: Catalogue,
                                                                          physics: PhysicsWorld) -> None:
    from langbench.scenes.geometry import quaternion_matrix

    vessels = {name for name, category in catalogue.categories.items() if category.upright}
    assert vessels == {"cup", "bowl", "mug", "plate"}
    shapes = physics.shapes(catalogue)
    cylinders = [name for name, c in catalogue.categories.items() if c.shape == "cylinder" and not c.upright]
    assert any(len(rest_poses(shapes.shape(name)).poses) > 1 for name in cylinders)  # a can may still lie on its side
    requests = [ObjectRequest(name, "black_table", 1) for name in sorted(vessels)]
    ups = []
    for seed in range(40):
        proposals = propose(houses[seed % len(houses)], catalogue, requests, sorted(vessels), 20, np.random.default_rng(seed), shapes)
        ups += [float(quaternion_matrix(p.orientation)[2, 2]) for p in proposals if p.category in vessels]
    assert len(ups) > 100 and min(ups) > 0.9998  # the vessel's own up points up (a yaw only)
