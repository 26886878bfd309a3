"""House plans: walls and the receptacles standing against them, with the regions objects rest on."""

from __future__ import annotations

import math
from dataclasses import dataclass

from langbench.world import Catalogue, Receptacle


@dataclass(frozen=True, slots=True)
class SupportRegion:
    """An axis-aligned rectangle (in the receptacle's frame, centred) at height `z` that objects rest on."""

    half_x: float
    half_y: float
    z: float


@dataclass(frozen=True, slots=True)
class ReceptaclePlacement:
    """A receptacle in a house: where it stands, which way it faces, what it measures."""

    name: str
    x: float
    y: float
    yaw: float  # radians; the front (the +y axis of its own frame) turned by yaw faces the room
    size: tuple[float, float, float]
    region: SupportRegion

    def to_world(self, local_x: float, local_y: float) -> tuple[float, float]:
        cos, sin = math.cos(self.yaw), math.sin(self.yaw)
        return self.x + cos * local_x - sin * local_y, self.y + sin * local_x + cos * local_y


@dataclass(frozen=True, slots=True)
class House:
    """A floor plan: a rectangular room of `width` x `depth` metres and its receptacles."""

    house_id: str
    width: float
    depth: float
    receptacles: dict[str, ReceptaclePlacement]


def support_region(receptacle: Receptacle) -> SupportRegion:
    """Table tops and seats hold objects on top; containers on an inner shelf with walls around it."""
    sx, sy, sz = receptacle.size
    if receptacle.opens:
        shelf = 0.45 * sz if sz > 1.0 else 0.55 * sz
        return SupportRegion(half_x=sx / 2 - 0.08, half_y=sy / 2 - 0.08, z=shelf)
    return SupportRegion(half_x=sx / 2 - 0.03, half_y=sy / 2 - 0.03, z=sz)


# The first house: (receptacle, wall, position along that wall in metres from its start).
_FIRST_LAYOUT = (
    ("fridge", "north", 0.6), ("left_counter", "north", 1.9), ("sink", "north", 3.1),
    ("right_counter", "north", 4.3), ("left_drawer", "north", 5.5), ("right_drawer", "north", 6.3),
    ("sofa", "south", 1.8), ("tv_stand", "east", 3.0), ("black_table", "south", 4.6),
    ("brown_table", "west", 2.0), ("chair", "west", 3.6),
)


def place_against_wall(receptacle: Receptacle, wall: str, offset: float, width: float, depth: float) -> ReceptaclePlacement:
    """Stand a receptacle with its back to `wall`, facing into the room; its long side along the wall."""
    sx, sy, _ = receptacle.size
    half_depth = sy / 2 + 0.02
    x, y, yaw = {
        "south": (offset, half_depth, math.pi / 2),
        "north": (offset, depth - half_depth, -math.pi / 2),
        "west": (half_depth, offset, 0.0),
        "east": (width - half_depth, offset, math.pi),
    }[wall]
    # The receptacle's own x axis runs along the wall; its front (+y of the frame) faces the room.
    return ReceptaclePlacement(receptacle.name, x, y, yaw - math.pi / 2, receptacle.size, support_region(receptacle))


def first_house(catalogue: Catalogue) -> House:
    """The foundation's single house: a kitchen along the north wall and a living area."""
    width, depth = 7.0, 6.0
    placements = {
        name: place_against_wall(catalogue.receptacles[name], wall, offset, width, depth)
        for name, wall, offset in _FIRST_LAYOUT
    }
    return House("house_000", width, depth, placements)


HOUSE_SETS = ("train",)


def house_set(name: str, catalogue: Catalogue) -> list[House]:
    """The houses a split may use; the foundation ships one training house."""
    if name not in HOUSE_SETS:
        raise KeyError(name)
    return [first_house(catalogue)]


def receptacle_neighbours(house: House) -> dict[str, tuple[str | None, str | None]]:
    """Each receptacle's (left, right) neighbour as seen facing it; the foundation knows none yet."""
    return {name: (None, None) for name in house.receptacles}
