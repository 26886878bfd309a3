"""Object geometry: primitives at catalogue size, furniture regions inside their furniture, a mesh directory replacing primitives."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import trimesh

from langbench.errors import CatalogueError
from langbench.domain import ObjectRequest
from langbench.scenes import House, sample_scene
from langbench.scenes.furniture import design
from langbench.scenes.geometry import CollisionKind, ShapeLibrary, matrix_quaternion, quaternion_matrix
from langbench.scenes.physics import PhysicsWorld
from langbench.world import Catalogue


def test_every_primitive_has_its_catalogue_size(catalogue: Catalogue) -> None:
    shapes = ShapeLibrary(catalogue)
    for name, category in catalogue.categories.items():
        shape = shapes.shape(name)
        assert shape.source == "primitive"
        assert np.allclose(shape.mesh.extents, category.size, atol=1e-6), name
        assert np.allclose(np.asarray(shape.half) * 2, category.size, atol=1e-6)


def test_support_regions_lie_within_their_furniture(catalogue: Catalogue) -> None:
    for name, receptacle in catalogue.receptacles.items():
        sx, sy, sz = receptacle.size
        made = design(receptacle)
        assert made.regions, name
        for region in made.regions:
            assert abs(region.cx) + region.half_x <= sx / 2 and abs(region.cy) + region.half_y <= sy / 2, (name, region.name)
            assert 0 < region.z <= sz and region.enclosed == receptacle.opens
            # a region rests on a part: some part's top is at the region's height under its centre
            assert any(abs(p.centre[2] + p.half[2] - region.z) < 1e-9 and abs(p.centre[0] - region.cx) <= p.half[0]
                       and abs(p.centre[1] - region.cy) <= p.half[1] for p in made.parts), (name, region.name)
    assert len(design(catalogue.receptacles["fridge"]).regions) == 3


def _write_box(path: Path, extents: tuple[float, float, float]) -> None:
    trimesh.creation.box(extents=extents).export(path)


def test_a_mesh_directory_replaces_a_primitive(tmp_path: Path, catalogue: Catalogue, houses: tuple[House, ...]) -> None:
    _write_box(tmp_path / "apple.obj", (2.0, 2.0, 3.0))  # a box in arbitrary units stands in for the apple
    _write_box(tmp_path / "rubiks_cube.glb", (1.0, 1.0, 1.0))
    shapes = ShapeLibrary(catalogue, tmp_path)
    apple = shapes.shape("apple")
    assert apple.source == str(tmp_path / "apple.obj") and apple.collision is CollisionKind.HULL
    assert len(apple.mesh.vertices) == 8  # the file's box, not the icosphere primitive
    assert np.allclose(apple.mesh.extents, catalogue.categories["apple"].size)
    assert shapes.shape("rubiks_cube").source.endswith("rubiks_cube.glb")
    assert shapes.shape("pear").source == "primitive"
    physics = PhysicsWorld(mesh_dir=tmp_path)
    try:
        scene = sample_scene(houses[0], catalogue, [ObjectRequest("apple", "black_table", 3)], [], 0, np.random.default_rng(1), physics)
    finally:
        physics.close()
    assert [o.object_id for o in scene.objects] == ["apple_1", "apple_2", "apple_3"]
    # a box-shaped apple rests on one of its faces, with that face on the table top
    table_top = houses[0].receptacles["black_table"].regions[0].z
    for o in scene.objects:
        up_in_body = quaternion_matrix(o.orientation)[2]
        assert np.abs(up_in_body).max() > 0.999
        assert o.position[2] - float(np.abs(up_in_body) @ np.asarray(apple.half)) == pytest.approx(table_top, abs=2e-4)


def test_a_bad_mesh_directory_or_file_is_a_catalogue_error_naming_it(tmp_path: Path, catalogue: Catalogue) -> None:
    with pytest.raises(CatalogueError, match="mesh directory not found"):
        ShapeLibrary(catalogue, tmp_path / "missing")
    (tmp_path / "pear.obj").write_text("this is not a mesh\n")
    with pytest.raises(CatalogueError) as caught:
        ShapeLibrary(catalogue, tmp_path).shape("pear")
    assert caught.value.where == str(tmp_path / "pear.obj")


def test_matrix_quaternion_inverts_quaternion_matrix_with_w_nonnegative_and_six_places() -> None:
    """The one matrix-to-quaternion of rest poses and the LLaRP importer: half turns included, no -0.0."""
    half_turns = [np.diag(d) for d in ([1.0, -1.0, -1.0], [-1.0, 1.0, -1.0], [-1.0, -1.0, 1.0])]
    assert [matrix_quaternion(m) for m in half_turns] == [(1.0, 0.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0), (0.0, 0.0, 1.0, 0.0)]
    quarter_turn_z = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    assert matrix_quaternion(np.eye(3)) == (0.0, 0.0, 0.0, 1.0) and matrix_quaternion(quarter_turn_z) == (0.0, 0.0, 0.707107, 0.707107)
    rng = np.random.default_rng(0)
    for q in [*rng.normal(size=(50, 4)), np.array([0.0, -0.6, 0.0, 0.8]), np.array([-0.6, 0.0, 0.0, -0.8])]:
        q /= np.linalg.norm(q)
        found = matrix_quaternion(quaternion_matrix(tuple(q)))
        assert found[3] >= 0 and np.allclose(found, q if q[3] >= 0 else -q, atol=1e-6)
        assert found == tuple(round(c, 6) for c in found) and not any(c == 0 and math.copysign(1.0, c) < 0 for c in found)
