"""What each receptacle is made of: solid boxes for physics and drawing, and the regions objects rest on.

Everything is in the receptacle's own frame: origin at the centre of its footprint on the floor,
x along the wall it stands against, +y its front (towards the room), z up. A design is chosen by
receptacle name; an unknown name falls back on a block (surface) or a cabinet (container), so the
catalogue can grow without code changes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from langbench.world import Receptacle

WALL = 0.04  # thickness of cabinet walls, shelves and table tops


@dataclass(frozen=True, slots=True)
class Part:
    """An axis-aligned solid box of a receptacle: centre and half extents in the receptacle frame."""

    centre: tuple[float, float, float]
    half: tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class SupportRegion:
    """A rectangle objects rest on: centre (cx, cy), half extents, height `z`, free height above it.

    `enclosed` regions lie inside a container (objects there are `inside` it); `clearance` is the
    height free above the region (None: open above).
    """

    name: str
    cx: float
    cy: float
    half_x: float
    half_y: float
    z: float
    clearance: float | None = None
    enclosed: bool = False

    @property
    def area(self) -> float:
        return 4 * self.half_x * self.half_y


@dataclass(frozen=True, slots=True)
class Design:
    """The solid parts of a receptacle, the regions it offers, and the door panel drawn when it is closed."""

    parts: tuple[Part, ...]
    regions: tuple[SupportRegion, ...]
    door: Part | None = None


def _box(x0: float, x1: float, y0: float, y1: float, z0: float, z1: float) -> Part:
    return Part(((x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2), ((x1 - x0) / 2, (y1 - y0) / 2, (z1 - z0) / 2))


def _top(name: str, x0: float, x1: float, y0: float, y1: float, z: float, margin: float = 0.02) -> SupportRegion:
    return SupportRegion(name, (x0 + x1) / 2, (y0 + y1) / 2, (x1 - x0) / 2 - margin, (y1 - y0) / 2 - margin, z)


def _block(sx: float, sy: float, sz: float) -> Design:
    """Counters and generic surfaces: a solid block, objects on its top."""
    x, y = sx / 2, sy / 2
    return Design((_box(-x, x, -y, y, 0, sz),), (_top("top", -x, x, -y, y, sz),))


def _table(sx: float, sy: float, sz: float) -> Design:
    """A top slab on four legs."""
    x, y, leg = sx / 2, sy / 2, 0.05
    legs = tuple(_box(a, a + leg, b, b + leg, 0, sz - WALL) for a in (-x, x - leg) for b in (-y, y - leg))
    return Design((_box(-x, x, -y, y, sz - WALL, sz), *legs), (_top("top", -x, x, -y, y, sz),))


def _chair(sx: float, sy: float, sz: float) -> Design:
    """A seat on legs with a backrest along its back edge."""
    table = _table(sx, sy, sz)
    x, y = sx / 2, sy / 2
    back = _box(-x, x, -y, -y + WALL, sz, sz + 0.45)
    return Design((*table.parts, back), (_top("seat", -x, x, -y + WALL, y, sz),))


def _sofa(sx: float, sy: float, sz: float) -> Design:
    """A base up to seat height, a backrest behind the seat and an arm at each end."""
    x, y, arm, rest = sx / 2, sy / 2, 0.15, 0.2
    parts = (
        _box(-x, x, -y, y, 0, sz),
        _box(-x, x, -y, -y + rest, sz, sz + 0.4),
        _box(-x, -x + arm, -y + rest, y, sz, sz + 0.18),
        _box(x - arm, x, -y + rest, y, sz, sz + 0.18),
    )
    return Design(parts, (_top("seat", -x + arm, x - arm, -y + rest, y, sz),))


def _tv_stand(sx: float, sy: float, sz: float) -> Design:
    """A low cabinet with a television standing at the back; objects go in front of it."""
    x, y = sx / 2, sy / 2
    screen = min(1.0, sx - 0.2) / 2
    parts = (_box(-x, x, -y, y, 0, sz), _box(-screen, screen, -y + 0.03, -y + 0.07, sz, sz + 0.6))
    return Design(parts, (_top("top", -x, x, -y + 0.1, y, sz),))


def _sink(sx: float, sy: float, sz: float) -> Design:
    """A cabinet with a basin let into its top; objects rest on the basin floor."""
    x, y, rim, depth = sx / 2, sy / 2, 0.06, 0.2
    floor = sz - depth
    parts = (
        _box(-x, x, -y, y, 0, floor),
        _box(-x, -x + rim, -y, y, floor, sz),
        _box(x - rim, x, -y, y, floor, sz),
        _box(-x + rim, x - rim, -y, -y + 2 * rim, floor, sz),
        _box(-x + rim, x - rim, y - rim, y, floor, sz),
    )
    return Design(parts, (_top("basin", -x + rim, x - rim, -y + 2 * rim, y - rim, floor, margin=0.01),))


def _shelved(sx: float, sy: float, sz: float, levels: tuple[float, ...], names: tuple[str, ...]) -> Design:
    """A box open at the front: back, sides, roof, and a shelf at each level; a door panel when closed."""
    x, y = sx / 2, sy / 2
    parts = [_box(-x, x, -y, -y + WALL, 0, sz), _box(-x, -x + WALL, -y, y, 0, sz), _box(x - WALL, x, -y, y, 0, sz),
             _box(-x, x, -y, y, sz - WALL, sz)]
    regions = []
    for index, level in enumerate(levels):
        parts.append(_box(-x + WALL, x - WALL, -y + WALL, y, level - WALL, level))
        ceiling = levels[index + 1] - WALL if index + 1 < len(levels) else sz - WALL
        region = _top(names[index], -x + WALL, x - WALL, -y + WALL, y - 0.04, level, margin=0.01)
        regions.append(SupportRegion(region.name, region.cx, region.cy, region.half_x, region.half_y, level,
                                     clearance=ceiling - level, enclosed=True))
    door = _box(-x, x, y - 0.03, y, 0, sz)
    return Design(tuple(parts), tuple(regions), door)


def _fridge(sx: float, sy: float, sz: float) -> Design:
    """Three storeys: the floor and two shelves."""
    return _shelved(sx, sy, sz, (0.1, 0.1 + (sz - 0.1) / 3, 0.1 + 2 * (sz - 0.1) / 3), ("floor", "shelf_1", "shelf_2"))


def _drawer_unit(sx: float, sy: float, sz: float) -> Design:
    """A cabinet whose top drawer is a tray with walls; objects rest on the tray's floor."""
    x, y, tray = sx / 2, sy / 2, sz / 2
    parts = (
        _box(-x, x, -y, y, 0, tray),
        _box(-x, -x + WALL, -y, y, tray, sz), _box(x - WALL, x, -y, y, tray, sz),
        _box(-x + WALL, x - WALL, -y, -y + WALL, tray, sz), _box(-x + WALL, x - WALL, y - WALL, y, tray, sz - WALL),
        _box(-x, x, -y, y, sz - WALL, sz),
    )
    region = _top("tray", -x + WALL, x - WALL, -y + WALL, y - WALL, tray, margin=0.01)
    region = SupportRegion(region.name, region.cx, region.cy, region.half_x, region.half_y, tray,
                           clearance=sz - WALL - tray, enclosed=True)
    return Design(parts, (region,), _box(-x, x, y - 0.02, y, tray, sz))


def _cabinet(sx: float, sy: float, sz: float) -> Design:
    """Generic container: a shelved box with one storey."""
    return _shelved(sx, sy, sz, (0.1,), ("floor",))


_DESIGNS: dict[str, Callable[[float, float, float], Design]] = {
    "chair": _chair, "black_table": _table, "brown_table": _table, "tv_stand": _tv_stand, "sink": _sink,
    "left_counter": _block, "right_counter": _block, "sofa": _sofa, "fridge": _fridge,
    "left_drawer": _drawer_unit, "right_drawer": _drawer_unit,
}


def design(receptacle: Receptacle) -> Design:
    """The design of a catalogue receptacle, sized from the catalogue."""
    fallback = _cabinet if receptacle.opens else _block
    return _DESIGNS.get(receptacle.name, fallback)(*receptacle.size)
