"""The orientations an object shape rests in on a flat support, computed once per shape and kept by its digest.

trimesh finds the stable faces of the shape's convex hull (the hull physics collides with) for a
centre of mass at the shape's origin, which is where pybullet puts it, and how likely a dropped object
lands on each. A pose is kept only when the object must tip by at least MIN_TIP_DEGREES before its
centre of mass leaves the support polygon: narrower faces are stable on paper but roll away in
pybullet (a 16-sided cylinder on one of its sides is fine, a sphere's small facets are not).
Placing an object exactly at one of these poses on a flat region is already its settled state.
Open vessels (the catalogue's `upright` categories: cups, bowls, mugs, plates) keep only the upright
pose, the shape's own up still pointing up, as a person would put them on a shelf.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import trimesh
from scipy.spatial import ConvexHull

from langbench.scenes.geometry import ObjectShape, matrix_quaternion, quaternion_matrix

MIN_TIP_DEGREES = 10.0  # pybullet rolls poses that tip by under 2.5 degrees at once, and (rarely) 8-degree ones within 0.5 s
FOOT_TOLERANCE = 1e-6  # metres: hull vertices this close to the lowest one touch the support
UPRIGHT_COSINE = math.cos(math.radians(1.0))  # a pose within a degree of the shape's own up is upright


@dataclass(frozen=True, slots=True)
class RestPose:
    """One way a shape rests on a flat support, before any yaw.

    `rotation` is the (x, y, z, w) quaternion taking the shape's own frame to the resting one; `height` is
    its centre above the support; `half` bounds it around its centre in the resting frame: half widths in
    x and y (symmetric, so any yaw keeps it inside) and half its total height in z.
    """

    rotation: tuple[float, float, float, float]
    height: float
    half: tuple[float, float, float]
    probability: float  # of landing so when dropped at random (trimesh), renormalised over the poses kept
    tip_degrees: float  # how far it tips before it falls over


@dataclass(frozen=True, slots=True)
class RestPoses:
    """A shape's rest poses, most probable first, and whether each tips by at least MIN_TIP_DEGREES."""

    poses: tuple[RestPose, ...]
    with_margin: bool  # False: no pose has the margin and `poses` holds the single most probable one

    def draw(self, rng: np.random.Generator) -> RestPose:
        """A pose drawn with its probability."""
        if len(self.poses) == 1:
            return self.poses[0]
        point = float(rng.random())
        total = 0.0
        for pose in self.poses:
            total += pose.probability
            if point < total:
                return pose
        return self.poses[-1]


def tip_degrees(rested: np.ndarray) -> float:
    """How far a resting hull (vertices, centre of mass at the origin) tips before its centre leaves its support."""
    lowest = float(rested[:, 2].min())
    foot = rested[rested[:, 2] < lowest + FOOT_TOLERANCE][:, :2]
    if len(foot) < 3:
        return 0.0
    try:
        edges = ConvexHull(foot).equations  # a x + b y + c <= 0 inside, (a, b) unit: -c is the origin's distance
    except Exception:  # qhull refuses a degenerate (collinear) foot: it rests on an edge
        return 0.0
    inside = float(min(-edge[2] for edge in edges))
    return max(0.0, math.degrees(math.atan2(inside, -lowest)))


def _pose(vertices: np.ndarray, quaternion: tuple[float, float, float, float], probability: float) -> RestPose:
    rested = vertices @ quaternion_matrix(quaternion).T
    low, high = float(rested[:, 2].min()), float(rested[:, 2].max())
    half_x, half_y = (float(np.abs(rested[:, axis]).max()) for axis in (0, 1))
    return RestPose(quaternion, -low, (half_x, half_y, (high - low) / 2), probability, tip_degrees(rested))


def compute_rest_poses(vertices: Sequence[Sequence[float]]) -> RestPoses:
    """The rest poses of a convex hull whose centre of mass is the origin (trimesh's stable-pose search)."""
    points = np.asarray(vertices, dtype=np.float64)
    hull = trimesh.convex.convex_hull(points)
    transforms, probabilities = trimesh.poses.compute_stable_poses(hull, center_mass=np.zeros(3), seed=0)
    candidates = [_pose(points, matrix_quaternion(np.asarray(t)[:3, :3]), float(p)) for t, p in zip(transforms, probabilities)]
    candidates.sort(key=lambda pose: (-round(pose.probability, 9), pose.rotation))  # one order on every machine
    kept = [pose for pose in candidates if pose.tip_degrees >= MIN_TIP_DEGREES]
    with_margin = bool(kept)
    if not kept:
        kept = candidates[:1]
    total = sum(pose.probability for pose in kept) or 1.0
    return RestPoses(tuple(RestPose(p.rotation, p.height, p.half, p.probability / total, p.tip_degrees) for p in kept), with_margin)


def up_cosine(pose: RestPose) -> float:
    """How closely a pose keeps the shape's own up (+z) pointing up: 1 upright, -1 upside down."""
    return float(quaternion_matrix(pose.rotation)[2, 2])


def upright_only(poses: RestPoses) -> RestPoses:
    """Only the upright pose(s), probabilities renormalised; the pose nearest upright when none is within a degree."""
    upright = [pose for pose in poses.poses if up_cosine(pose) >= UPRIGHT_COSINE] or [max(poses.poses, key=up_cosine)]
    total = sum(pose.probability for pose in upright) or 1.0
    kept = tuple(RestPose(p.rotation, p.height, p.half, p.probability / total, p.tip_degrees) for p in upright)
    return RestPoses(kept, all(p.tip_degrees >= MIN_TIP_DEGREES for p in kept))


_CACHE: dict[tuple[str, bool], RestPoses] = {}


def rest_poses(shape: ObjectShape, upright: bool = False) -> RestPoses:
    """The rest poses of an object shape (only the upright one with `upright`), computed once per distinct hull in a process."""
    key = (shape.digest, upright)
    poses = _CACHE.get(key)
    if poses is None:
        if upright:
            poses = upright_only(rest_poses(shape))
        else:
            poses = compute_rest_poses(shape.hull_vertices)
        _CACHE[key] = poses
    return poses


def compose(yaw: float, rotation: Sequence[float]) -> tuple[float, float, float, float]:
    """The (x, y, z, w) quaternion of `rotation` followed by a turn of `yaw` about the vertical; rounded, no -0.0."""
    sz, cz = math.sin(yaw / 2), math.cos(yaw / 2)
    x, y, z, w = rotation
    sign = -1.0 if cz * w - sz * z < 0 else 1.0  # one of the two equal quaternions: w >= 0
    return (round(sign * (cz * x - sz * y), 6) + 0.0, round(sign * (cz * y + sz * x), 6) + 0.0,
            round(sign * (cz * z + sz * w), 6) + 0.0, round(sign * (cz * w - sz * z), 6) + 0.0)
