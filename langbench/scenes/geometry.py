"""Object shapes as trimesh meshes at real-world size, and the footprint used to keep them apart."""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
import trimesh

from langbench.world import Category


@lru_cache(maxsize=None)
def category_mesh(category: Category) -> trimesh.Trimesh:
    """The primitive standing in for a category, centred at the origin, z up, sized from the catalogue."""
    sx, sy, sz = category.size
    if category.shape == "sphere":
        mesh = trimesh.creation.icosphere(subdivisions=2, radius=0.5)
        mesh.apply_scale((sx, sy, sz))
    elif category.shape == "cylinder":
        mesh = trimesh.creation.cylinder(radius=0.5, height=1.0, sections=24)
        mesh.apply_scale((sx, sy, sz))
    else:
        mesh = trimesh.creation.box(extents=(sx, sy, sz))
    return mesh


def footprint_radius(category: Category) -> float:
    """Radius of the smallest origin-centred circle that holds the mesh's outline from above, any yaw."""
    vertices = np.asarray(category_mesh(category).vertices)
    return float(np.max(np.hypot(vertices[:, 0], vertices[:, 1])))


def half_height(category: Category) -> float:
    bounds = category_mesh(category).bounds
    return float(bounds[1][2] - bounds[0][2]) / 2


def yaw_quaternion(yaw: float) -> tuple[float, float, float, float]:
    """Rotation about z as an (x, y, z, w) quaternion, the order pybullet uses."""
    return (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))
