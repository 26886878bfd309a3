"""Put the objects an instruction needs, plus clutter, at rest on support regions without overlap.

Each object takes one of its shape's rest poses (scenes/rest.py) and a random yaw. Sampling works in
each receptacle's own frame: an object is a rectangle (its resting footprint at that yaw) that must lie
inside a region, fit under the region's ceiling, and keep a gap from every rectangle already there; a
receptacle takes at most its catalogue capacity. The object is put exactly at rest on the region;
scenes/settling.py decides whether a proposed scene still needs simulating.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from langbench.errors import Rejection, RejectionReason
from langbench.domain import ObjectRequest
from langbench.scenes.furniture import SupportRegion
from langbench.scenes.geometry import ShapeLibrary
from langbench.scenes.house import House, ReceptaclePlacement
from langbench.scenes.rest import RestPose, RestPoses, compose, rest_poses
from langbench.world import Catalogue

POSITION_TRIES = 20  # tries per region to find a free spot for one object
CLUTTER_RECEPTACLES = 3  # receptacles a clutter object tries before it is left out
GAP = 0.01  # metres kept free between footprints
SNUG = 1e-4  # metres added when packing one footprint beside another, so touching never counts as overlap
HEIGHT_STEP = 1e-4  # metres: stored heights are rounded up to this, so an object never starts inside its support


@dataclass(frozen=True, slots=True)
class Proposal:
    """An object where sampling put it: at rest on its region at `orientation`, which is a rest pose turned by `yaw`.

    `half` bounds it in the resting frame before the yaw (half widths, half height) and `height` is its
    centre's height above the support at rest; `margin` is False for a pose that tips by less than the
    rest poses' margin (its shape had no better one).
    """

    object_id: str
    category: str
    receptacle: str
    region: str
    position: tuple[float, float, float]
    yaw: float
    orientation: tuple[float, float, float, float]
    half: tuple[float, float, float]
    height: float
    margin: bool = True


@dataclass(frozen=True, slots=True)
class Footprint:
    """A rotated rectangle on a support region (centre, half sides, the cosine and sine of its yaw), grown by
    half the gap kept around it. Overlap is the separating-axis test in closed form: along each of the four
    edge directions, the centres are further apart than the two rectangles reach."""

    x: float
    y: float
    half_x: float
    half_y: float
    cos: float
    sin: float
    reach: float  # distance from the centre to a corner

    @classmethod
    def of(cls, x: float, y: float, half_x: float, half_y: float, yaw: float, gap: float = 0.0) -> "Footprint":
        hx, hy = half_x + gap / 2, half_y + gap / 2
        return cls(x, y, hx, hy, math.cos(yaw), math.sin(yaw), math.hypot(hx, hy))

    @property
    def extents(self) -> tuple[float, float]:
        """Half its extent along the region's x and y axes."""
        c, s = abs(self.cos), abs(self.sin)
        return c * self.half_x + s * self.half_y, s * self.half_x + c * self.half_y

    def overlaps(self, other: "Footprint") -> bool:
        """Whether the two rectangles share any point (touching counts)."""
        dx, dy = other.x - self.x, other.y - self.y
        reach = self.reach + other.reach
        if dx * dx + dy * dy > reach * reach:
            return False
        c1, s1, c2, s2 = self.cos, self.sin, other.cos, other.sin
        turn_cos, turn_sin = abs(c1 * c2 + s1 * s2), abs(s1 * c2 - c1 * s2)
        return not (
            abs(dx * c1 + dy * s1) > self.half_x + turn_cos * other.half_x + turn_sin * other.half_y
            or abs(dy * c1 - dx * s1) > self.half_y + turn_sin * other.half_x + turn_cos * other.half_y
            or abs(dx * c2 + dy * s2) > other.half_x + turn_cos * self.half_x + turn_sin * self.half_y
            or abs(dy * c2 - dx * s2) > other.half_y + turn_sin * self.half_x + turn_cos * self.half_y
        )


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
            other_x, other_y = other.extents
            reach_x = other_x + ex + GAP / 2 + SNUG
            reach_y = other_y + ey + GAP / 2 + SNUG
            beside += [(other.x + side * reach_x, y) for side in (-1, 1) for y in (low_y, other.y, high_y)]
            beside += [(x, other.y + side * reach_y) for side in (-1, 1) for x in (low_x, other.x, high_x)]
        return [corners[i] for i in rng.permutation(len(corners))] + [beside[i] for i in rng.permutation(len(beside))]

    @staticmethod
    def _inside(region: SupportRegion, x: float, y: float, ex: float, ey: float) -> bool:
        return abs(x - region.cx) <= region.half_x - ex + 1e-9 and abs(y - region.cy) <= region.half_y - ey + 1e-9

    def _regions_for(self, half: tuple[float, float, float]) -> list[SupportRegion]:
        """The regions an object of these half extents fits under."""
        return [r for r in self.placement.regions if r.clearance is None or 2 * half[2] < r.clearance - 0.01]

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
    spots leave no room for all of them. Raises Rejection(RejectionReason.NO_ROOM) when even packing
    fails; clutter that finds no spot is left out, so the clutter count is an upper bound by design.
    """
    def receptacle(name: str) -> _Receptacle:
        return _Receptacle(house.receptacles[name], catalogue.receptacles[name].capacity)

    free = {name: receptacle(name) for name in house.receptacles}
    names = sorted(free)

    def poses_of(category: str) -> RestPoses:
        return rest_poses(shapes.shape(category), catalogue.categories[category].upright)

    def pose(category: str) -> RestPose:
        return poses_of(category).draw(rng)

    requested = [(r.category, r.receptacle) for r in requests for _ in range(r.count)]
    poses = [pose(category) for category, _ in requested]
    found: dict[int, Spot] = {}
    for name in dict.fromkeys(where for _, where in requested):  # each receptacle's requested objects as a group
        members = [i for i, (_, where) in enumerate(requested) if where == name]
        halves = [poses[i].half for i in members]
        group = [free[name].try_place(half, rng) for half in halves]
        if None in group:  # random spots left no room for the whole group: start again, packed
            free[name] = receptacle(name)
            packed = free[name].pack(halves, rng)
            if isinstance(packed, int):
                raise Rejection(RejectionReason.NO_ROOM, f"{requested[members[packed]][0]} on {name}")
            group = list(packed)
        found.update((i, spot) for i, spot in zip(members, group) if spot is not None)
    placed = [(category, where, poses[i], found[i]) for i, (category, where) in enumerate(requested)]
    if clutter_categories and clutter_count > 0:
        choices = rng.integers(len(clutter_categories), size=clutter_count).tolist()
        orders = np.argsort(rng.random((clutter_count, len(names))), axis=1, kind="stable")[:, :CLUTTER_RECEPTACLES].tolist()
        for index, order in zip(choices, orders):  # each a category and the receptacles it tries, in a random order
            category = clutter_categories[index]
            rest = pose(category)
            for option in (names[i] for i in order):
                spot = free[option].try_place(rest.half, rng)
                if spot is not None:
                    placed.append((category, option, rest, spot))
                    break  # clutter that finds no spot is left out
    numbering: Counter[str] = Counter()
    proposals = []
    for category, option, rest, (region, local_x, local_y, local_yaw) in placed:
        where = free[option].placement
        x, y = where.to_world(local_x, local_y)
        yaw = round(_wrap(where.yaw + local_yaw), 4) + 0.0
        numbering[category] += 1
        proposals.append(Proposal(
            f"{category}_{numbering[category]}", category, option, region.name,
            (round(x, 4) + 0.0, round(y, 4) + 0.0, resting_height(region.z, rest.height)),
            yaw, compose(yaw, rest.rotation), rest.half, rest.height, poses_of(category).with_margin,
        ))
    return proposals


def resting_height(support: float, height: float) -> float:
    """The stored height of a centre `height` above a support at `support`: rounded up, never into the support."""
    return round(math.ceil(round((support + height) / HEIGHT_STEP, 6)) * HEIGHT_STEP, 4) + 0.0
