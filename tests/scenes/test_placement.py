"""Placement: deterministic, inside capacity, no interpenetration, unstable or impossible requests rejected with a reason."""

from __future__ import annotations

import itertools
import math
from collections import Counter

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from langbench.errors import Rejection, RejectionReason
from langbench.domain import ObjectRequest
from langbench.scenes import House, PlacedScene, sample_scene
from langbench.scenes.geometry import quaternion_matrix
from langbench.scenes.physics import PhysicsWorld
from langbench.scenes.placement import Footprint, Proposal, resting_height
from langbench.scenes.settling import settle
from langbench.scenes.rest import compose, rest_poses
from langbench.world import Catalogue


def _scene(houses: tuple[House, ...], catalogue: Catalogue, physics: PhysicsWorld, seed: int, requests: tuple[ObjectRequest, ...] = ()) -> PlacedScene:
    rng = np.random.default_rng(seed)
    return sample_scene(houses[seed % len(houses)], catalogue, requests, catalogue.training_categories, 30, rng, physics)


def _obb_overlap(a: tuple[np.ndarray, np.ndarray, np.ndarray], b: tuple[np.ndarray, np.ndarray, np.ndarray], slack: float) -> bool:
    """Whether two oriented boxes (centre, rotation, half extents) overlap deeper than `slack` (separating axes)."""
    (ca, ra, ha), (cb, rb, hb) = a, b
    axes = [ra[:, i] for i in range(3)] + [rb[:, i] for i in range(3)]
    axes += [np.cross(ra[:, i], rb[:, j]) for i in range(3) for j in range(3)]
    for axis in axes:
        norm = np.linalg.norm(axis)
        if norm < 1e-9:
            continue
        axis = axis / norm
        reach = np.abs(ra.T @ axis) @ ha + np.abs(rb.T @ axis) @ hb
        if abs(float((cb - ca) @ axis)) > reach - slack:
            return False
    return True


def _hull_outline(shape_vertices: tuple, position: tuple, orientation: tuple) -> tuple[np.ndarray, float, float]:
    """An object's hull seen from above (its 2-D convex hull, world frame) and its lowest and highest z."""
    points = np.asarray(shape_vertices) @ quaternion_matrix(orientation).T + np.asarray(position)
    flat = points[:, :2]
    return flat[ConvexHull(flat).vertices], float(points[:, 2].min()), float(points[:, 2].max())


def _polygons_overlap(a: np.ndarray, b: np.ndarray, slack: float) -> bool:
    """Whether two convex polygons overlap deeper than `slack` (separating axes: every edge normal of both)."""
    for polygon in (a, b):
        for start, end in zip(polygon, np.roll(polygon, -1, axis=0)):
            normal = np.array([start[1] - end[1], end[0] - start[0]])
            normal /= np.linalg.norm(normal)
            if min(a @ normal) > max(b @ normal) - slack or min(b @ normal) > max(a @ normal) - slack:
                return False
    return True


def test_same_rng_gives_the_same_scene_and_no_negative_zero(houses: tuple[House, ...], catalogue: Catalogue, physics: PhysicsWorld) -> None:
    first = _scene(houses, catalogue, physics, 3)
    _scene(houses, catalogue, physics, 4)  # another episode in between must not change the outcome
    assert _scene(houses, catalogue, physics, 3) == first
    numbers = [v for o in first.objects for v in (*o.position, *o.orientation)]
    assert all(math.copysign(1.0, v) > 0 for v in numbers if v == 0.0)
    fresh = PhysicsWorld()  # a worker that never simulated anything else gives the same bytes
    try:
        assert _scene(houses, catalogue, fresh, 3) == first
    finally:
        fresh.close()


@pytest.mark.parametrize("seed", range(6))
def test_objects_stay_in_capacity_apart_and_where_they_were_put(seed: int, houses: tuple[House, ...], catalogue: Catalogue, physics: PhysicsWorld) -> None:
    requests = (ObjectRequest("apple", "fridge", 2), ObjectRequest("bowl", "left_drawer", 1), ObjectRequest("book", "sofa", 1))
    scene = _scene(houses, catalogue, physics, seed, requests)
    house = houses[seed % len(houses)]
    assert len(scene.objects) >= 25
    per_receptacle = Counter(o.receptacle for o in scene.objects)
    assert all(count <= catalogue.receptacles[name].capacity for name, count in per_receptacle.items())
    numbers = Counter()
    for o in scene.objects:
        numbers[o.category] += 1
        assert o.object_id == f"{o.category}_{numbers[o.category]}"
    assert [o.receptacle for o in scene.objects[:4]] == ["fridge", "fridge", "left_drawer", "sofa"]
    shapes = physics.shapes(catalogue)
    outlines = []
    for o in scene.objects:
        p = house.receptacles[o.receptacle]
        region = next(r for r in p.regions if r.name == o.region)
        outline, lowest, highest = _hull_outline(shapes.shape(o.category).hull_vertices, o.position, o.orientation)
        assert -1e-6 <= lowest - region.z < 2e-4, (o.object_id, lowest, region.z)  # resting on its region (quaternions are rounded)
        assert region.enclosed == catalogue.receptacles[o.receptacle].opens
        if region.clearance is not None:
            assert highest < region.z + region.clearance
        outlines.append((outline, lowest, highest))
    for (i, (a, a_low, a_high)), (j, (b, b_low, b_high)) in itertools.combinations(enumerate(outlines), 2):
        apart_in_height = a_high <= b_low or b_high <= a_low
        assert apart_in_height or not _polygons_overlap(a, b, slack=0.001), (scene.objects[i].object_id, scene.objects[j].object_id)


def test_more_than_a_receptacle_holds_is_rejected_as_no_room(houses: tuple[House, ...], catalogue: Catalogue, physics: PhysicsWorld) -> None:
    capacity = catalogue.receptacles["chair"].capacity
    with pytest.raises(Rejection) as caught:
        sample_scene(houses[0], catalogue, [ObjectRequest("block", "chair", capacity + 1)], [], 0, np.random.default_rng(0), physics)
    assert caught.value.reason is RejectionReason.NO_ROOM
    assert caught.value.detail == "block on chair"


def _over_edge(house: House, catalogue: Catalogue, physics: PhysicsWorld, category: str, beyond: float, number: int = 1) -> Proposal:
    """An object at its most probable rest pose on the black table, pushed out over its front edge until its
    centre is `beyond` metres past it."""
    table = house.receptacles["black_table"]
    rest = rest_poses(physics.shapes(catalogue).shape(category)).poses[0]
    x, y = table.to_world(0.0, table.size[1] / 2 + beyond)
    return Proposal(f"{category}_{number}", category, "black_table", "top", (x, y, resting_height(table.regions[0].z, rest.height)),
                    table.yaw, compose(table.yaw, rest.rotation), rest.half, rest.height)


UNSTABLE = {RejectionReason.FELL, RejectionReason.TIPPED, RejectionReason.MOVED}


@pytest.mark.parametrize("category, beyond, reasons", [
    ("book", 0.03, UNSTABLE),  # centre 3 cm past the edge: tips, slides or falls
    ("can", 0.01, UNSTABLE),
    ("apple", 0.2, {RejectionReason.FELL}),  # nothing under it at all
    ("plate", 0.3, {RejectionReason.FELL}),
])
def test_an_object_forced_over_an_edge_is_rejected_with_its_reason(category: str, beyond: float, reasons: set[RejectionReason], houses: tuple[House, ...],
                                                                    catalogue: Catalogue, physics: PhysicsWorld) -> None:
    house = houses[0]
    steady = _over_edge(house, catalogue, physics, category, -0.15)
    assert settle(house, catalogue, [steady], physics).objects[0].object_id == f"{category}_1"
    with pytest.raises(Rejection) as caught:
        settle(house, catalogue, [steady, _over_edge(house, catalogue, physics, category, beyond, 2)], physics)
    assert caught.value.reason in reasons
    assert caught.value.detail.startswith(f"{category}_2 ")


def test_footprint_overlap_agrees_with_an_oriented_box_test() -> None:
    rng = np.random.default_rng(0)
    agreed = overlapping = 0
    for _ in range(2000):
        a, b = ((*rng.uniform(-0.3, 0.3, 2), *rng.uniform(0.01, 0.2, 2), rng.uniform(-math.pi, math.pi)) for _ in range(2))
        fast = Footprint.of(*a).overlaps(Footprint.of(*b))
        boxes = [(np.array([x, y, 0.0]), quaternion_matrix((0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))), np.array([hx, hy, 1.0]))
                 for x, y, hx, hy, yaw in (a, b)]
        agreed += fast == _obb_overlap(*boxes, slack=0.0)
        overlapping += fast
    assert agreed == 2000 and 200 < overlapping < 1800  # both outcomes well represented
    grown = Footprint.of(0.0, 0.0, 0.1, 0.1, 0.0, gap=0.02)  # the gap keeps neighbours apart: 2 cm between them now overlap
    assert grown.overlaps(Footprint.of(0.215, 0.0, 0.1, 0.1, 0.0, gap=0.02))
    assert not grown.overlaps(Footprint.of(0.225, 0.0, 0.1, 0.1, 0.0, gap=0.02))


@pytest.mark.parametrize("receptacle, categories", [
    ("chair", ("plate", "bowl")),  # random spots fit these about 1 time in 300
    ("tv_stand", ("book", "bowl", "plate")),  # a row on a narrow top: corners alone hold two of them
])
def test_a_tight_request_is_packed_rather_than_rejected(receptacle: str, categories: tuple[str, ...], houses: tuple[House, ...],
                                                        catalogue: Catalogue, physics: PhysicsWorld) -> None:
    requests = [ObjectRequest(category, receptacle, 1) for category in categories]
    shapes = physics.shapes(catalogue)
    for seed in range(12):
        scene = sample_scene(houses[seed % 5], catalogue, requests, catalogue.training_categories, 30, np.random.default_rng(seed), physics)
        packed = scene.objects[:len(categories)]
        assert [(o.category, o.receptacle) for o in packed] == [(category, receptacle) for category in categories]
        outlines = [_hull_outline(shapes.shape(o.category).hull_vertices, o.position, o.orientation)[0] for o in packed]
        assert not any(_polygons_overlap(a, b, slack=0.001) for a, b in itertools.combinations(outlines, 2))
