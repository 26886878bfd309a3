"""Put the objects an instruction needs, plus clutter, on support regions without overlap, then settle them.

Sampling works in each receptacle's own frame: an object is a rectangle (its footprint at a random
yaw) that must lie inside a region, fit under the region's ceiling, and keep a gap from every
rectangle already there; a receptacle takes at most its catalogue capacity. The proposals are then
settled in pybullet and any object that falls, tips or moves beyond a tolerance rejects the scene.
"""

from __future__ import annotations

import enum
import math
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from langbench.errors import Rejection
from langbench.domain import ObjectRequest
from langbench.scenes.furniture import SupportRegion
from langbench.scenes.geometry import ShapeLibrary, yaw_quaternion
from langbench.scenes.house import House, ReceptaclePlacement
from langbench.scenes.physics import DROP, SETTLE_STEPS, BodySpec, PhysicsWorld, Settled
from langbench.world import Catalogue

POSITION_TRIES = 20  # tries per region to find a free spot for one object
CLUTTER_RECEPTACLES = 3  # receptacles a clutter object tries before it is left out
GAP = 0.01  # metres kept free between footprints
SNUG = 1e-4  # metres added when packing one footprint beside another, so touching never counts as overlap
MOVE_TOLERANCE = 0.02  # metres an object may shift while settling
TILT_TOLERANCE = 15.0  # degrees an object may tilt while settling
FALL_DEPTH = 0.02  # metres below its start that count as having fallen
REST_SPEED = 0.05  # m/s: anything faster at the end of settling is still on its way somewhere


class SceneReject(str, enum.Enum):
    """Why a scene candidate was dropped."""

    NO_ROOM = "no_room_on_receptacle"
    FELL = "fell_while_settling"
    TIPPED = "tipped_while_settling"
    MOVED = "moved_while_settling"


@dataclass(frozen=True, slots=True)
class PlacedObject:
    """An object of an episode at its settled pose, on or in `receptacle` (on its support `region`)."""

    object_id: str
    category: str
    receptacle: str
    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]
    region: str = ""


@dataclass(frozen=True, slots=True)
class PlacedScene:
    house_id: str
    objects: tuple[PlacedObject, ...]


@dataclass(frozen=True, slots=True)
class Proposal:
    """An object where sampling put it, before settling."""

    object_id: str
    category: str
    receptacle: str
    region: str
    position: tuple[float, float, float]
    yaw: float


@dataclass(frozen=True, slots=True)
class Footprint:
    """A rotated rectangle on a support region, grown by half the gap kept around it, with what the
    separating-axis test needs computed once: its corners and its two edge directions."""

    x: float
    y: float
    reach: float  # distance from the centre to a corner
    corners: tuple[tuple[float, float], ...]
    axes: tuple[tuple[float, float], tuple[float, float]]

    @classmethod
    def of(cls, x: float, y: float, half_x: float, half_y: float, yaw: float, gap: float = 0.0) -> "Footprint":
        hx, hy = half_x + gap / 2, half_y + gap / 2
        c, s = math.cos(yaw), math.sin(yaw)
        corners = tuple((x + c * a - s * b, y + s * a + c * b) for a, b in ((hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy)))
        return cls(x, y, math.hypot(hx, hy), corners, ((c, s), (-s, c)))

    def overlaps(self, other: "Footprint") -> bool:
        if math.hypot(self.x - other.x, self.y - other.y) > self.reach + other.reach:
            return False
        for ax, ay in self.axes + other.axes:
            mine = [px * ax + py * ay for px, py in self.corners]
            theirs = [px * ax + py * ay for px, py in other.corners]
            if max(mine) < min(theirs) or max(theirs) < min(mine):
                return False
        return True


def _weighted_order(weights: Sequence[float], rng: np.random.Generator) -> list[int]:
    """Indices in a random order, each next one drawn with probability proportional to its weight."""
    if len(weights) == 1:
        return [0]
    keys = rng.random(len(weights)) ** (1.0 / np.asarray(weights))  # Efraimidis-Spirakis keys
    return [int(i) for i in np.argsort(-keys, kind="stable")]


Spot = tuple[SupportRegion, float, float, float]  # region, x, y, yaw in the receptacle frame


class _Receptacle:
    """Free space on one receptacle: the footprints already on each of its regions, in its own frame."""

    def __init__(self, placement: ReceptaclePlacement, capacity: int) -> None:
        self.placement = placement
        self.capacity = capacity
        self.count = 0
        self.taken: dict[str, list[Footprint]] = {r.name: [] for r in placement.regions}

    def try_place(self, half: tuple[float, float, float], rng: np.random.Generator) -> Spot | None:
        """A free random (region, x, y, yaw) in the receptacle frame for an object of these half extents, or None."""
        if self.count >= self.capacity:
            return None
        regions = self._regions_for(half)
        if not regions:
            return None
        for index in _weighted_order([r.area for r in regions], rng):
            region = regions[index]
            for u_yaw, u_x, u_y in rng.random((POSITION_TRIES, 3)).tolist():  # one numpy call per region, not three per try
                yaw = math.pi * (2 * u_yaw - 1)
                cos, sin = abs(math.cos(yaw)), abs(math.sin(yaw))
                span_x = region.half_x - (cos * half[0] + sin * half[1])
                span_y = region.half_y - (sin * half[0] + cos * half[1])
                if span_x <= 0 or span_y <= 0:
                    continue
                x, y = region.cx + span_x * (2 * u_x - 1), region.cy + span_y * (2 * u_y - 1)
                footprint = Footprint.of(x, y, half[0], half[1], yaw, GAP)
                if self._free(region, footprint):
                    return self._take(region, footprint, yaw)
        return None

    def pack(self, halves: Sequence[tuple[float, float, float]], rng: np.random.Generator) -> list[Spot] | int:
        """Spots for a group that random spots could not fit, or the index of the first that does not fit.

        Largest first, each square into a free corner or beside the last: how a person fits a plate and a
        bowl on a chair seat, or a row of three on a narrow shelf.
        """
        spots: dict[int, Spot] = {}
        for index in sorted(range(len(halves)), key=lambda i: -halves[i][0] * halves[i][1]):
            spot = self._corner_spot(halves[index], rng)
            if spot is None:
                return index
            spots[index] = spot
        return [spots[i] for i in range(len(halves))]

    def _corner_spot(self, half: tuple[float, float, float], rng: np.random.Generator) -> Spot | None:
        """A free spot square to a region, in one of its corners or flush beside an object packed there already;
        regions, yaws and spots in a random order."""
        if self.count >= self.capacity:
            return None
        regions = self._regions_for(half)
        for region in (regions[i] for i in _weighted_order([r.area for r in regions], rng)):
            for yaw in rng.permutation((0.0, math.pi / 2)).tolist():
                ex, ey = (half[0], half[1]) if yaw == 0.0 else (half[1], half[0])
                if region.half_x < ex or region.half_y < ey:
                    continue
                for x, y in self._square_spots(region, ex, ey, rng):
                    footprint = Footprint.of(x, y, half[0], half[1], yaw, GAP)
                    if self._inside(region, x, y, ex, ey) and self._free(region, footprint):
                        return self._take(region, footprint, yaw)
        return None

    def _square_spots(self, region: SupportRegion, ex: float, ey: float, rng: np.random.Generator) -> list[tuple[float, float]]:
        """Centres for an object of extents (ex, ey): the region's corners, then flush beside each footprint on it."""
        low_x, high_x = region.cx - (region.half_x - ex), region.cx + (region.half_x - ex)
        low_y, high_y = region.cy - (region.half_y - ey), region.cy + (region.half_y - ey)
        corners = [(x, y) for x in (low_x, high_x) for y in (low_y, high_y)]
        beside = []
        for other in self.taken[region.name]:
            reach_x = max(abs(px - other.x) for px, _ in other.corners) + ex + GAP / 2 + SNUG
            reach_y = max(abs(py - other.y) for _, py in other.corners) + ey + GAP / 2 + SNUG
            beside += [(other.x + side * reach_x, y) for side in (-1, 1) for y in (low_y, other.y, high_y)]
            beside += [(x, other.y + side * reach_y) for side in (-1, 1) for x in (low_x, other.x, high_x)]
        return [corners[i] for i in rng.permutation(len(corners))] + [beside[i] for i in rng.permutation(len(beside))]

    @staticmethod
    def _inside(region: SupportRegion, x: float, y: float, ex: float, ey: float) -> bool:
        return abs(x - region.cx) <= region.half_x - ex + 1e-9 and abs(y - region.cy) <= region.half_y - ey + 1e-9

    def _regions_for(self, half: tuple[float, float, float]) -> list[SupportRegion]:
        """The regions an object of these half extents fits under."""
        return [r for r in self.placement.regions if r.clearance is None or 2 * half[2] + DROP < r.clearance - 0.01]

    def _free(self, region: SupportRegion, footprint: Footprint) -> bool:
        return not any(footprint.overlaps(other) for other in self.taken[region.name])

    def _take(self, region: SupportRegion, footprint: Footprint, yaw: float) -> Spot:
        self.taken[region.name].append(footprint)
        self.count += 1
        return region, footprint.x, footprint.y, yaw


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


def propose(
    house: House, catalogue: Catalogue, requests: Sequence[ObjectRequest], clutter_categories: Sequence[str],
    clutter_count: int, rng: np.random.Generator, shapes: ShapeLibrary,
) -> list[Proposal]:
    """Requested objects first, where the instruction needs them; then clutter wherever there is room.

    A receptacle's requested objects go to random spots, or are packed into its corners when random
    spots leave no room for all of them. Raises Rejection(SceneReject.NO_ROOM) when even packing
    fails; clutter that finds no spot is left out, so the clutter count is an upper bound by design.
    """
    def receptacle(name: str) -> _Receptacle:
        return _Receptacle(house.receptacles[name], catalogue.receptacles[name].capacity)

    free = {name: receptacle(name) for name in house.receptacles}
    names = sorted(free)
    requested = [(r.category, r.receptacle) for r in requests for _ in range(r.count)]
    found: dict[int, Spot] = {}
    for name in dict.fromkeys(where for _, where in requested):  # each receptacle's requested objects as a group
        members = [i for i, (_, where) in enumerate(requested) if where == name]
        halves = [shapes.shape(requested[i][0]).half for i in members]
        group = [free[name].try_place(half, rng) for half in halves]
        if None in group:  # random spots left no room for the whole group: start again, packed
            free[name] = receptacle(name)
            packed = free[name].pack(halves, rng)
            if isinstance(packed, int):
                raise Rejection(SceneReject.NO_ROOM, f"{requested[members[packed]][0]} on {name}")
            group = list(packed)
        found.update((i, spot) for i, spot in zip(members, group) if spot is not None)
    placed = [(category, where, found[i]) for i, (category, where) in enumerate(requested)]
    if clutter_categories:
        for index in rng.integers(len(clutter_categories), size=clutter_count):
            category = clutter_categories[int(index)]
            half = shapes.shape(category).half
            for option in (names[int(i)] for i in rng.permutation(len(names))[:CLUTTER_RECEPTACLES]):
                spot = free[option].try_place(half, rng)
                if spot is not None:
                    placed.append((category, option, spot))
                    break  # clutter that finds no spot is left out
    numbering: Counter[str] = Counter()
    proposals = []
    for category, option, (region, local_x, local_y, local_yaw) in placed:
        half = shapes.shape(category).half
        where = free[option].placement
        x, y = where.to_world(local_x, local_y)
        numbering[category] += 1
        proposals.append(Proposal(
            f"{category}_{numbering[category]}", category, option, region.name,
            (round(x, 4) + 0.0, round(y, 4) + 0.0, round(region.z + half[2] + DROP, 4) + 0.0),
            round(_wrap(where.yaw + local_yaw), 4) + 0.0,
        ))
    return proposals


def instability(result: Settled) -> tuple[SceneReject, str] | None:
    """Why a settled body is not at rest where it was put (reason and how much), or None when it is."""
    if result.drop > FALL_DEPTH:
        return SceneReject.FELL, f"fell {result.drop:.3f} m"
    if result.tilt > TILT_TOLERANCE:
        return SceneReject.TIPPED, f"tilted {result.tilt:.0f} degrees"
    if result.drift > MOVE_TOLERANCE or result.speed > REST_SPEED:
        return SceneReject.MOVED, f"moved {result.drift:.3f} m, still at {result.speed:.2f} m/s"
    return None


def settle_scenes(catalogue: Catalogue, scenes: Sequence[tuple[House, Sequence[Proposal]]], physics: PhysicsWorld,
                  steps: int = SETTLE_STEPS) -> list[PlacedScene | Rejection]:
    """Settle many scenes in one go (cheaper per scene, same outcome): each a PlacedScene, or the Rejection of its first unstable object."""
    bodies = [[BodySpec(p.category, p.receptacle, p.position, yaw_quaternion(p.yaw)) for p in proposals] for _, proposals in scenes]
    outcomes: list[PlacedScene | Rejection] = []
    for (house, proposals), results in zip(scenes, physics.settle_many(catalogue, list(zip((h for h, _ in scenes), bodies)), steps)):
        objects = []
        for proposal, result in zip(proposals, results):
            problem = instability(result)
            if problem is not None:
                outcomes.append(Rejection(problem[0], f"{proposal.object_id} {problem[1]}"))
                break
            objects.append(PlacedObject(proposal.object_id, proposal.category, proposal.receptacle, result.position,
                                        result.orientation, proposal.region))
        else:
            outcomes.append(PlacedScene(house.house_id, tuple(objects)))
    return outcomes


def settle(house: House, catalogue: Catalogue, proposals: Sequence[Proposal], physics: PhysicsWorld, steps: int = SETTLE_STEPS) -> PlacedScene:
    """Settle the proposals in pybullet; the first object that fell, tipped or moved rejects the scene."""
    outcome = settle_scenes(catalogue, [(house, proposals)], physics, steps)[0]
    if isinstance(outcome, Rejection):
        raise outcome
    return outcome


def sample_scene(
    house: House,
    catalogue: Catalogue,
    requests: Sequence[ObjectRequest],
    clutter_categories: Sequence[str],
    clutter_count: int,
    rng: np.random.Generator,
    physics: PhysicsWorld,
) -> PlacedScene:
    """Sample a populated scene and settle it: Rejection(SceneReject.X) when no room or unstable."""
    proposals = propose(house, catalogue, requests, clutter_categories, clutter_count, rng, physics.shapes(catalogue))
    return settle(house, catalogue, proposals, physics)
