"""House plans drawn from a seed: a rectangular room, a kitchen run and a living area, all against walls.

A wall is named by compass direction. Along a wall, offsets run left to right as seen by someone
in the room facing that wall. Each receptacle's frame has x along the wall (its +x is the viewer's
left) and +y pointing into the room, so `yaw` is the angle of its x axis.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from langbench.errors import CatalogueError
from langbench.scenes.furniture import Design, SupportRegion, design
from langbench.world import Catalogue, Receptacle
from langbench.world.layout import wall_neighbours

HOUSE_SEED = 20260101  # the library of houses is a pure function of this seed and the catalogue
HOUSE_COUNT = 105
SPLIT_SIZES = {"train": 63, "val": 21, "test": 21}
HOUSE_SETS = tuple(SPLIT_SIZES)
KITCHEN = ("fridge", "left_counter", "sink", "right_counter", "left_drawer", "right_drawer")
BACK_GAP = 0.02  # metres between a receptacle's back and its wall
CLEARANCE = 0.08  # metres kept free between receptacles
APPROACH = 0.6  # metres of free floor in front of every receptacle, for the robot to stand in
LIVING_AWAY_FROM_KITCHEN = 0.85  # chance that a living-area piece tries a wall without kitchen units
LAYOUT_TRIES = 200  # bounded retries: per receptacle for a free spot, per house for a whole layout


class Wall(str, enum.Enum):
    """The four walls of the rectangular room, named by the direction they face from its middle."""

    NORTH = "north"
    EAST = "east"
    SOUTH = "south"
    WEST = "west"

    def frame(self, width: float, depth: float) -> tuple[tuple[float, float], tuple[float, float], float]:
        """(left corner as seen facing the wall, unit vector left-to-right along it, its length)."""
        return {
            Wall.NORTH: ((0.0, depth), (1.0, 0.0), width),
            Wall.EAST: ((width, depth), (0.0, -1.0), depth),
            Wall.SOUTH: ((width, 0.0), (-1.0, 0.0), width),
            Wall.WEST: ((0.0, 0.0), (0.0, 1.0), depth),
        }[self]

    def right(self) -> "Wall":
        """The wall that meets this one at its right-hand end (clockwise seen from above)."""
        order = list(Wall)
        return order[(order.index(self) + 1) % 4]


@dataclass(frozen=True, slots=True)
class ReceptaclePlacement:
    """A receptacle in a house: where it stands, which wall it backs onto, what it measures and offers."""

    name: str
    x: float
    y: float
    yaw: float  # radians: direction of the receptacle's x axis; its front (+y) faces the room
    size: tuple[float, float, float]
    wall: Wall
    offset: float  # centre's distance along the wall from its left end, seen facing it
    design: Design

    @property
    def regions(self) -> tuple[SupportRegion, ...]:
        return self.design.regions

    def to_world(self, local_x: float, local_y: float) -> tuple[float, float]:
        cos, sin = math.cos(self.yaw), math.sin(self.yaw)
        return self.x + cos * local_x - sin * local_y, self.y + sin * local_x + cos * local_y

    def footprint(self, front: float = 0.0) -> tuple[float, float, float, float]:
        """World-axis bounds (x0, y0, x1, y1), optionally extended `front` metres into the room."""
        hx, hy = self.size[0] / 2, self.size[1] / 2
        corners = [self.to_world(sx * hx, -hy if sy < 0 else hy + front) for sx in (-1, 1) for sy in (-1, 1)]
        xs, ys = [c[0] for c in corners], [c[1] for c in corners]
        return min(xs), min(ys), max(xs), max(ys)

    def approach(self) -> tuple[float, float, float]:
        """Where the robot stands to reach this receptacle: (x, y, heading facing it)."""
        x, y = self.to_world(0.0, self.size[1] / 2 + APPROACH / 2 + 0.1)
        return x, y, self.yaw - math.pi / 2


@dataclass(frozen=True, slots=True)
class House:
    """A floor plan: a rectangular room of `width` x `depth` metres and its receptacles."""

    house_id: str
    width: float
    depth: float
    receptacles: dict[str, ReceptaclePlacement]

    def start_pose(self) -> tuple[float, float, float]:
        """Where the robot stands before its first nav: the middle of the room, facing north."""
        return self.width / 2, self.depth / 2, math.pi / 2


def _clean(value: float) -> float:
    """Rounded to 0.1 mm, never -0.0: the same layout always serialises to the same bytes."""
    return round(value, 4) + 0.0


def place_against_wall(receptacle: Receptacle, wall: Wall, offset: float, width: float, depth: float) -> ReceptaclePlacement:
    """Stand a receptacle with its back to `wall`, centred `offset` metres along it, facing the room."""
    (ox, oy), (dx, dy), _ = wall.frame(width, depth)
    inward = (dy, -dx)  # the room lies to the right of the left-to-right direction, seen from above
    back = receptacle.size[1] / 2 + BACK_GAP
    x = ox + dx * offset + inward[0] * back
    y = oy + dy * offset + inward[1] * back
    # local +x is the viewer's left, against the left-to-right direction; 0.0 - v avoids -0.0 (north gets +pi)
    yaw = math.atan2(0.0 - dy, 0.0 - dx)
    return ReceptaclePlacement(receptacle.name, _clean(x), _clean(y), _clean(yaw), receptacle.size, wall,
                               _clean(offset), design(receptacle))


def _overlaps(a: tuple[float, float, float, float], b: tuple[float, float, float, float], gap: float) -> bool:
    return a[0] < b[2] + gap and b[0] < a[2] + gap and a[1] < b[3] + gap and b[1] < a[3] + gap


def _fits(candidate: ReceptaclePlacement, placed: list[ReceptaclePlacement], width: float, depth: float) -> bool:
    """Inside the room, clear of the others, and neither blocks the floor in front of the other."""
    x0, y0, x1, y1 = candidate.footprint(APPROACH)
    if x0 < 0 or y0 < 0 or x1 > width or y1 > depth:
        return False
    own, reach = candidate.footprint(), candidate.footprint(APPROACH)
    return not any(
        _overlaps(own, other.footprint(), CLEARANCE) or _overlaps(reach, other.footprint(), 0.0)
        or _overlaps(own, other.footprint(APPROACH), 0.0)
        for other in placed
    )


def _kitchen_order(rng: np.random.Generator) -> list[str]:
    """The kitchen run left to right: any order in which each 'left' unit stands left of its 'right' twin."""
    order = [KITCHEN[int(i)] for i in rng.permutation(len(KITCHEN))]
    for left, right in (("left_counter", "right_counter"), ("left_drawer", "right_drawer")):
        i, j = order.index(left), order.index(right)
        if i > j:
            order[i], order[j] = right, left
    return order


def _layout(catalogue: Catalogue, rng: np.random.Generator, width: float, depth: float) -> list[ReceptaclePlacement] | None:
    """One attempt at a layout: the kitchen run (straight or round a corner), then the living area."""
    receptacles = catalogue.receptacles
    kitchen = [name for name in _kitchen_order(rng) if name in receptacles]
    wall = list(Wall)[int(rng.integers(4))]
    split = len(kitchen) if rng.random() < 0.5 else int(rng.integers(2, len(kitchen) - 1))
    corner = max(receptacles[n].size[1] for n in kitchen) + BACK_GAP + APPROACH + CLEARANCE + 0.05
    placed: list[ReceptaclePlacement] = []
    for names, run_wall, start in ((kitchen[:split], wall, None), (kitchen[split:], wall.right(), corner)):
        if not names:
            continue
        length = run_wall.frame(width, depth)[2]
        gaps = rng.uniform(0.0, 0.15, size=len(names))
        run = sum(receptacles[n].size[0] for n in names) + float(gaps.sum())
        if start is None:
            # a straight run may stand anywhere; the first half of an L ends at the corner
            start = rng.uniform(0.1, max(0.1, length - run - 0.1)) if split == len(kitchen) else length - run - 0.02
        offset = float(start)
        for name, gap in zip(names, gaps):
            size = receptacles[name].size[0]
            candidate = place_against_wall(receptacles[name], run_wall, offset + size / 2, width, depth)
            if not _fits(candidate, placed, width, depth):
                return None
            placed.append(candidate)
            offset += size + float(gap)
    living = [name for name in receptacles if name not in KITCHEN]
    # the living area keeps to the walls the kitchen leaves free, mostly
    living_walls = [w for w in Wall if all(p.wall is not w for p in placed)] or list(Wall)
    for index in rng.permutation(len(living)):
        receptacle = receptacles[living[int(index)]]
        for _ in range(LAYOUT_TRIES):
            walls = living_walls if rng.random() < LIVING_AWAY_FROM_KITCHEN else list(Wall)
            spot_wall = walls[int(rng.integers(len(walls)))]
            length = spot_wall.frame(width, depth)[2]
            half = receptacle.size[0] / 2
            candidate = place_against_wall(receptacle, spot_wall, float(rng.uniform(half, length - half)), width, depth)
            if _fits(candidate, placed, width, depth):
                placed.append(candidate)
                break
        else:
            return None
    return placed


def generate_house(catalogue: Catalogue, index: int, seed: int = HOUSE_SEED) -> House:
    """House number `index` of the seeded library; the same seed and catalogue always give the same house."""
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(index,)))
    for _ in range(LAYOUT_TRIES):
        width = round(float(rng.uniform(6.5, 9.0)), 1)
        depth = round(float(rng.uniform(5.5, 8.0)), 1)
        placed = _layout(catalogue, rng, width, depth)
        if placed is not None:
            return House(f"house_{index:03d}", width, depth, {p.name: p for p in sorted(placed, key=lambda p: p.name)})
    raise CatalogueError(f"no layout of the catalogue's receptacles fits house {index} after {LAYOUT_TRIES} tries")


_LIBRARIES: dict[tuple[tuple[str, str, tuple[float, float, float]], ...], tuple[House, ...]] = {}


def house_library(catalogue: Catalogue) -> tuple[House, ...]:
    """All houses of the seeded library, built once per process and catalogue receptacle set."""
    key = tuple((r.name, r.kind.value, r.size) for r in catalogue.receptacles.values())
    if key not in _LIBRARIES:
        _LIBRARIES[key] = tuple(generate_house(catalogue, index) for index in range(HOUSE_COUNT))
    return _LIBRARIES[key]


def house_by_id(house_id: str, catalogue: Catalogue) -> House | None:
    """One house of the library by its id (house_NNN), built alone; None for an id the library does not hold."""
    number = house_id.removeprefix("house_")
    if not number.isdigit() or house_id != f"house_{int(number):03d}" or int(number) >= HOUSE_COUNT:
        return None
    return generate_house(catalogue, int(number))


def house_set(name: str, catalogue: Catalogue) -> list[House]:
    """The houses of a set: train, val and test are disjoint slices of the library (63 / 21 / 21)."""
    if name not in SPLIT_SIZES:
        raise KeyError(name)
    start = 0
    for set_name, size in SPLIT_SIZES.items():
        if set_name == name:
            return list(house_library(catalogue)[start:start + size])
        start += size
    raise KeyError(name)


def receptacle_neighbours(house: House) -> dict[str, tuple[str | None, str | None]]:
    """Each receptacle's (left, right) neighbour on the same wall, as seen standing in the room facing it.

    None at the end of a wall run: neighbours never wrap round a corner, so every "left of X"
    names exactly one receptacle or none. Computed by `world.layout.wall_neighbours` from the poses an
    episode stores, so the environment reads the same neighbours off the episode.
    """
    return wall_neighbours({name: (p.x, p.y, p.yaw) for name, p in house.receptacles.items()})
