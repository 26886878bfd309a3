"""Object shapes as trimesh meshes at the catalogue's real-world sizes: primitives, or real meshes from a directory.

A mesh directory holds at most one `<category>.obj` or `<category>.glb` per category (spaces in
the category name as underscores); a mesh found there replaces the primitive. Every mesh is centred
on its bounding box and scaled per axis to the catalogue size, so the size the planner, the
placement and the pictures use is the catalogue's whatever the file's units.
"""

from __future__ import annotations

import enum
import hashlib
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
from scipy.spatial.transform import Rotation

from langbench.errors import CatalogueError
from langbench.world import Catalogue, Category

MESH_SUFFIXES = (".obj", ".glb")
SPHERE_FLAT = 0.8  # a round primitive keeps a flat patch at the bottom (fraction of its half height) to rest on


class CollisionKind(str, enum.Enum):
    """How physics models a category: an exact box where the shape is one, else the convex hull.

    (pybullet cylinders would be exact too but cost about four times a hull to create.)
    """

    BOX = "box"
    HULL = "hull"


@dataclass(frozen=True, slots=True)
class ObjectShape:
    """One category's geometry: the mesh (centred, z up), its half extents and its collision model."""

    mesh: trimesh.Trimesh
    half: tuple[float, float, float]
    collision: CollisionKind
    source: str  # "primitive" or the mesh file it was read from
    hull_vertices: tuple[tuple[float, float, float], ...]  # the convex hull physics collides with
    digest: str  # sha256 of the hull's vertices: shapes with equal hulls rest alike (scenes/rest.py keys on it)


def _fit(mesh: trimesh.Trimesh, size: tuple[float, float, float]) -> trimesh.Trimesh:
    """Centre on the bounding box and scale each axis to the catalogue size."""
    low, high = mesh.bounds
    mesh.apply_translation(-(low + high) / 2)
    extents = np.maximum(high - low, 1e-9)
    mesh.apply_scale(np.asarray(size) / extents)
    return mesh


def primitive_mesh(category: Category) -> tuple[trimesh.Trimesh, CollisionKind]:
    """The primitive standing in for a category, with the collision model that matches it exactly."""
    if category.shape == "sphere":
        mesh = trimesh.creation.icosphere(subdivisions=1, radius=1.0)
        vertices = mesh.vertices.copy()
        vertices[:, 2] = np.maximum(vertices[:, 2], -SPHERE_FLAT)
        return _fit(trimesh.Trimesh(vertices, mesh.faces, process=False), category.size), CollisionKind.HULL
    if category.shape == "cylinder":
        mesh = trimesh.creation.cylinder(radius=1.0, height=1.0, sections=16)
        return _fit(mesh, category.size), CollisionKind.HULL
    return trimesh.creation.box(extents=category.size), CollisionKind.BOX


def load_mesh(path: Path, category: Category) -> trimesh.Trimesh:
    """A real mesh file as one trimesh, fitted to the category's size; errors name the file."""
    try:
        loaded = trimesh.load(path, force="mesh")
    except Exception as exc:  # trimesh raises many kinds for a bad file; all mean the same to the user
        raise CatalogueError(f"cannot read mesh ({exc})".splitlines()[0], path) from None
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.vertices) < 4:
        raise CatalogueError("mesh file holds no triangles", path)
    return _fit(loaded.copy(), category.size)


class ShapeLibrary:
    """The shapes of a catalogue's categories, built on first use; `mesh_dir` replaces primitives."""

    def __init__(self, catalogue: Catalogue, mesh_dir: Path | None = None) -> None:
        self.catalogue = catalogue
        self.mesh_dir = mesh_dir
        self._shapes: dict[str, ObjectShape] = {}
        if mesh_dir is not None and not mesh_dir.is_dir():
            raise CatalogueError("mesh directory not found", mesh_dir)

    def _mesh_file(self, category: str) -> Path | None:
        if self.mesh_dir is None:
            return None
        for suffix in MESH_SUFFIXES:
            path = self.mesh_dir / f"{category.replace(' ', '_')}{suffix}"
            if path.is_file():
                return path
        return None

    def shape(self, category: str) -> ObjectShape:
        if category not in self._shapes:
            spec = self.catalogue.categories[category]
            path = self._mesh_file(category)
            if path is None:
                mesh, collision = primitive_mesh(spec)
                source = "primitive"
            else:
                mesh, collision, source = load_mesh(path, spec), CollisionKind.HULL, str(path)
            half = tuple(float(v) for v in (mesh.bounds[1] - mesh.bounds[0]) / 2)
            vertices = np.asarray(mesh.convex_hull.vertices, dtype=np.float64)
            hull = tuple(tuple(float(v) for v in vertex) for vertex in vertices)
            digest = hashlib.sha256(vertices.tobytes()).hexdigest()
            self._shapes[category] = ObjectShape(mesh, half, collision, source, hull, digest)  # type: ignore[arg-type]
        return self._shapes[category]


def meshes_digest(mesh_dir: Path | None) -> str | None:
    """sha256 over the names and bytes of the mesh files, None without a mesh directory."""
    if mesh_dir is None:
        return None
    if not mesh_dir.is_dir():
        raise CatalogueError("mesh directory not found", mesh_dir)
    digest = hashlib.sha256()
    for path in sorted(mesh_dir.iterdir()):
        if path.is_file():
            digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


def yaw_quaternion(yaw: float) -> tuple[float, float, float, float]:
    """A turn of `yaw` radians about the vertical as an (x, y, z, w) quaternion, the order pybullet uses."""
    return (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


def matrix_quaternion(matrix: np.ndarray) -> tuple[float, float, float, float]:
    """The (x, y, z, w) quaternion of a 3x3 rotation matrix (scipy's), w >= 0, rounded to 6 places with no -0.0.

    The one rounding every stored orientation uses: rest poses (and so the generated shards) and the LLaRP importer.
    """
    quaternion = Rotation.from_matrix(matrix).as_quat()
    if quaternion[3] < 0:
        quaternion = -quaternion
    return tuple(round(float(c), 6) + 0.0 for c in quaternion)  # type: ignore[return-value]


def quaternion_matrix(quaternion: tuple[float, float, float, float]) -> np.ndarray:
    """The 3x3 rotation of an (x, y, z, w) quaternion."""
    x, y, z, w = quaternion
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])
