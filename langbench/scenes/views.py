"""Which views the camera takes where the robot stands: the overview, then close-ups of the objects it draws too small.

The overview frames a receptacle and every object on or in it (scenes/framing.py), but a frame that
holds objects 1.5 m apart draws a 3 cm strawberry in a few dozen pixels, and a shelf board, a
basin's rim or a neighbour may stand in front of an object. So the views are planned from the
listed objects' models and poses and the receptacle's solid parts alone. An object's predicted
pixels at REFERENCE_SIZE are its silhouette across its own sight line (its model's front faces,
rasterised flat) scaled by distance and angle off the optical axis, times the squared share of
sight lines to points inside it that no box (a furniture part, another object's box) cuts. The
objects the overview would draw under MIN_PIXELS x MARGIN get close-ups, each from the first of a
few directions that shows it, then grouped, tightest first, while one shot still draws every
member large enough. The plan never depends on the size frames are drawn at, so a 128 px
observation shows the same views as a 336 px one. numpy and scipy only: the camera
(scenes/camera.py) draws the shots and names them.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from itertools import combinations

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from langbench.scenes.framing import FIELD_OF_VIEW, Shot, frame

MIN_PIXELS = 150  # every object the symbolic view lists covers at least this many pixels in one of the views at REFERENCE_SIZE
REFERENCE_SIZE = 336  # the frame side views are planned for, whatever size they are drawn at
MARGIN = 1.3  # the prediction samples occlusion coarsely and leaves out the stretch at a frame's edges: plan for 30% more pixels
MAX_VIEWS = 6  # the overview and at most five close-ups
SILHOUETTE_CELLS = 32  # grid cells along an object's longer projected side when its silhouette is rasterised


@dataclass(frozen=True, slots=True)
class Boxes:
    """Solid boxes that may stand between the camera and an object: centres (n x 3), rotations (n x 3 x 3), half extents (n x 3)."""

    centres: np.ndarray
    rotations: np.ndarray
    halves: np.ndarray

    def blocked(self, eye: np.ndarray, points: np.ndarray, skip: int = -1) -> np.ndarray:
        """Which sight lines from `eye` to `points` (k x 3) pass through a box (box `skip` aside): k booleans."""
        origin = np.einsum("bji,bj->bi", self.rotations, eye - self.centres)[:, None]  # the eye in each box's frame
        towards = np.einsum("bji,kj->bki", self.rotations, points - eye)  # boxes x points x 3
        half = self.halves[:, None]
        with np.errstate(divide="ignore", invalid="ignore"):
            near, far = (-half - origin) / towards, (half - origin) / towards
        parallel, within = towards == 0, np.abs(origin) <= half  # a sight line parallel to a slab stays in or out of it
        low = np.where(parallel, np.where(within, -np.inf, np.inf), np.minimum(near, far))
        high = np.where(parallel, np.where(within, np.inf, -np.inf), np.maximum(near, far))
        enter, leave = low.max(axis=2), high.min(axis=2)
        hits = (enter < leave) & (leave > 0) & (enter < 1 - 1e-6)
        if 0 <= skip < len(hits):
            hits[skip] = False
        return hits.any(axis=0)


Direction = tuple[float, float]  # degrees below the horizontal, degrees the heading turns from the receptacle's front (+: from the right)


@dataclass(frozen=True, slots=True)
class Target:
    """A listed object as views are planned for it.

    `corners` (8 x 3) are its box's; `samples` (k x 3) points inside it whose sight lines say how
    much of it shows; `blocker` its own index among the solid boxes; `area(direction, sight)` its
    silhouette (m^2) seen along the unit vector `sight` by a camera looking from `direction`.
    """

    corners: np.ndarray
    samples: np.ndarray
    blocker: int
    area: Callable[[Direction, np.ndarray], float]


def heading(front: tuple[float, float], turn: float) -> tuple[float, float]:
    """`front` turned `turn` degrees counter-clockwise seen from above: the camera moves to the viewer's right."""
    c, s = math.cos(math.radians(turn)), math.sin(math.radians(turn))
    return (c * front[0] - s * front[1], s * front[0] + c * front[1])


def silhouette_area(triangles: np.ndarray, normals: np.ndarray, forward: np.ndarray, right: np.ndarray, up: np.ndarray) -> float:
    """The area a model (triangles T x 3 x 3 and face normals T x 3, world-turned) covers seen from afar along `forward`.

    Its front faces are projected onto the image plane and rasterised on a grid of SILHOUETTE_CELLS
    cells along the longer side; a closed model's front faces cover exactly its silhouette.
    """
    facing = triangles[normals @ forward < 0]
    if not len(facing):
        return 0.0
    flat = np.stack([facing @ right, facing @ up], axis=-1)
    low, high = flat.reshape(-1, 2).min(axis=0), flat.reshape(-1, 2).max(axis=0)
    step = float((high - low).max()) / SILHOUETTE_CELLS
    if step <= 0:
        return 0.0
    columns, rows = (np.ceil((high - low) / step).astype(int) + 1).tolist()
    gx, gy = np.meshgrid(low[0] + (np.arange(columns) + 0.5) * step, low[1] + (np.arange(rows) + 0.5) * step)
    cells = np.stack([gx.ravel(), gy.ravel()], axis=1)

    def side(a: np.ndarray, b: np.ndarray) -> np.ndarray:  # triangles x cells: which side of edge a->b each cell centre lies on
        return ((b[:, 0] - a[:, 0])[:, None] * (cells[None, :, 1] - a[:, 1, None])
                - (b[:, 1] - a[:, 1])[:, None] * (cells[None, :, 0] - a[:, 0, None]))

    a, b, c = flat[:, 0], flat[:, 1], flat[:, 2]
    first, second, third = side(a, b), side(b, c), side(c, a)
    inside = ((first >= 0) & (second >= 0) & (third >= 0)) | ((first <= 0) & (second <= 0) & (third <= 0))
    return float(inside.any(axis=0).sum()) * step * step


def focal_length(size: int = REFERENCE_SIZE) -> float:
    """Pixels per unit of lateral offset at unit depth, for a frame `size` pixels high."""
    return size / 2 / math.tan(math.radians(FIELD_OF_VIEW) / 2)


def hull_area(points: np.ndarray, sight: np.ndarray) -> float:
    """The area of the convex hull of `points` (n x 3) seen from afar along the unit vector `sight`."""
    right = np.cross(sight, (0.0, 0.0, 1.0))
    right = right / np.linalg.norm(right) if np.linalg.norm(right) > 1e-9 else np.array([1.0, 0.0, 0.0])
    flat = np.stack([points @ right, points @ np.cross(right, sight)], axis=1)
    try:
        return float(ConvexHull(flat).volume)  # a plane hull's volume is its area
    except QhullError:  # seen edge on
        return 0.0


def predicted_pixels(target: Target, shot: Shot, direction: Direction, solids: Boxes, size: int = REFERENCE_SIZE) -> float:
    """About how many pixels `target` covers in `shot` (looking from `direction`) at `size`.

    A patch of area A across the sight line, at distance r and angle t off the optical axis, covers
    A f^2 / (r^2 cos^3 t) pixels. The share s of its sample points no solid hides scales that as s^2:
    the samples are few and inside the object, so a partly hidden object is predicted warily.
    """
    eye = np.asarray(shot.eye)
    axis = np.asarray(shot.target) - eye
    sight = target.corners.mean(axis=0) - eye
    distance = float(np.linalg.norm(sight))
    cosine = float(sight @ axis) / (distance * float(np.linalg.norm(axis)))
    shown = 1.0 - float(solids.blocked(eye, target.samples, target.blocker).mean())
    return target.area(direction, sight / distance) * focal_length(size) ** 2 / (distance**2 * cosine**3) * shown**2


def _reach(shot: Shot) -> float:
    return math.dist(shot.eye, shot.target)


def close_ups(targets: Sequence[Target], solids: Boxes, overview: Shot, front: tuple[float, float],
              directions: Sequence[Direction]) -> list[tuple[tuple[int, ...], Direction, Shot]]:
    """The groups of targets the overview (taken from `directions[0]`) draws too small, each with the shot framing it.

    Each such target gets the first of `directions` from which a shot of it alone draws it large
    enough, else the one drawing it largest (none when that is the overview). Groups of one
    direction then merge, the pair whose merged shot is tightest first, while that shot still draws
    every member large enough; and, whatever their directions, while there are more than
    MAX_VIEWS - 1 groups. Ties go to the earlier pair: the plan is deterministic.
    """
    need = MIN_PIXELS * MARGIN

    def fits(members: tuple[int, ...], shot: Shot, direction: Direction) -> bool:
        return all(predicted_pixels(targets[i], shot, direction, solids) >= need for i in members)

    def shot_of(members: tuple[int, ...], direction: Direction) -> Shot:
        return frame(np.vstack([targets[i].corners for i in members]), heading(front, direction[1]), direction[0])

    groups: dict[tuple[int, ...], tuple[Direction, Shot]] = {}
    for i, target in enumerate(targets):
        in_overview = predicted_pixels(target, overview, directions[0], solids)
        if in_overview >= need:
            continue
        tried: list[tuple[float, Direction, Shot]] = []  # each direction's shot of it alone, until one draws it large enough
        for direction in directions:
            shot = shot_of((i,), direction)
            tried.append((predicted_pixels(target, shot, direction, solids), direction, shot))
            if tried[-1][0] >= need:
                break
        pixels, direction, shot = tried[-1] if tried[-1][0] >= need else max(tried, key=lambda entry: entry[0])
        if pixels <= in_overview:
            continue  # no close-up shows it better than the overview
        groups[(i,)] = (direction, shot)
    merged: dict[tuple[tuple[int, ...], Direction], Shot] = {}
    while len(groups) > 1:
        forced = len(groups) >= MAX_VIEWS
        best: tuple[float, tuple[int, ...], tuple[int, ...], tuple[int, ...], Direction, Shot] | None = None
        for a, b in combinations(groups, 2):
            direction = groups[a][0]
            if direction != groups[b][0] and not forced:
                continue
            members = tuple(sorted(a + b))
            if (members, direction) not in merged:
                merged[members, direction] = shot_of(members, direction)
            shot = merged[members, direction]
            if (forced or fits(members, shot, direction)) and (best is None or _reach(shot) < best[0]):
                best = (_reach(shot), a, b, members, direction, shot)
        if best is None:
            break
        _, a, b, members, direction, shot = best
        del groups[a], groups[b]
        groups[members] = (direction, shot)
    return [(members, direction, shot) for members, (direction, shot) in groups.items()]


def side_of(offset: float) -> str:
    """Where along a receptacle a close-up looks: `offset` is its centre's image-right offset in half widths."""
    return "left" if offset < -1 / 3 else "right" if offset > 1 / 3 else "middle"


def level_names(count: int) -> tuple[str, ...]:
    """The names of a receptacle's support levels, bottom up (a fridge's floor and shelves: bottom, middle, top)."""
    return {1: ("",), 2: ("bottom", "top"), 3: ("bottom", "middle", "top")}.get(count, tuple(f"level {k + 1}" for k in range(count)))


def close_up_label(noun: str, levels: Sequence[int], count: int, offset: float, turn: float) -> str:
    """What a close-up shows, for the prompt: "close-up of the fridge's top shelf, left" (never what objects are there)."""
    names = level_names(count)
    shown = sorted(set(levels))
    if count == 1 or len(shown) == count:
        where = f"the {noun}"
    elif len(shown) == 1:
        where = f"the {noun}'s {names[shown[0]]} shelf"
    else:
        where = f"the {noun}'s {' and '.join(names[k] for k in shown)} shelves"
    seen = "" if turn == 0 else f", seen from the {'right' if turn > 0 else 'left'}"
    return f"close-up of {where}, {side_of(offset)}{seen}"
