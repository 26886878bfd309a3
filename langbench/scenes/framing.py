"""Where the camera stands to show a set of points: a fixed heading and pitch, the distance that fits them all.

The camera looks at a receptacle from its front, pitched down (steeply over a basin, shallowly into
a container's shelves), and backs off along its line of sight until every point (the corners of the
objects the robot sees there, else the receptacle's support) lies inside the field of view with a
margin, but never closer than MIN_DISTANCE, so small things come out large and the furniture
around them stays recognisable. Pure numpy: the camera (scenes/camera.py) turns a Shot into pixels.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

FIELD_OF_VIEW = 60.0  # degrees, vertical and (square frames) horizontal
FILL = 0.95  # the points fill at most this share of the half field of view
MIN_DISTANCE = 0.55  # metres from the centre of what is shown
SURFACE_PITCH = 45.0  # degrees below the horizontal: tables, counters, the sofa
CONTAINER_PITCH = 25.0  # into a fridge's shelves or a drawer's tray, under its roof
BASIN_PITCH = 70.0  # over a rim: objects in the sink's basin sit 0.2 m below it
STEEP_PITCH = 85.0  # a close-up nearly straight down: an object tucked against a rim or behind a neighbour
TURN = 35.0  # degrees a close-up may turn from the receptacle's front, to see past a neighbour or along a wall


@dataclass(frozen=True, slots=True)
class Shot:
    """A camera pose: the eye, the point looked at, and the up direction (world z)."""

    eye: tuple[float, float, float]
    target: tuple[float, float, float]


def frame(points: np.ndarray, front: tuple[float, float], pitch: float, fov: float = FIELD_OF_VIEW,
          min_distance: float = MIN_DISTANCE) -> Shot:
    """The shot looking at `points` (n x 3, world) from the side `front` (unit x, y) points to, `pitch` degrees down."""
    low, high = points.min(axis=0), points.max(axis=0)
    target = (low + high) / 2
    forward, right, up = view_axes(front, pitch)
    offsets = points - target
    depth = offsets @ forward
    slope = math.tan(math.radians(fov) / 2) * FILL
    needed = np.maximum(np.abs(offsets @ right), np.abs(offsets @ up)) / slope - depth
    distance = max(min_distance, float(needed.max()))
    eye = target - distance * forward
    return Shot(tuple(float(v) for v in eye), tuple(float(v) for v in target))  # type: ignore[arg-type]


def view_axes(front: tuple[float, float], pitch: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The unit line of sight, image right and image up of a camera facing back along `front`, `pitch` degrees down."""
    p = math.radians(pitch)
    forward = np.array([-front[0] * math.cos(p), -front[1] * math.cos(p), -math.sin(p)])
    right = np.cross(forward, (0.0, 0.0, 1.0))
    right /= np.linalg.norm(right)
    return forward, right, np.cross(right, forward)


def box_corners(centre: np.ndarray, rotation: np.ndarray, half: np.ndarray) -> np.ndarray:
    """The 8 corners (8 x 3) of a box of half extents `half`, turned by `rotation` (3 x 3), at `centre`."""
    signs = np.array([(a, b, c) for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)], dtype=np.float64)
    return (signs * half) @ rotation.T + centre
