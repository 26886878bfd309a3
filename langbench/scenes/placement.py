"""Put the objects an instruction needs, plus clutter, on support regions without overlap, then settle them."""

from __future__ import annotations

import enum
import math
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from langbench.errors import Rejection
from langbench.grounding import ObjectRequest
from langbench.scenes.geometry import footprint_radius, yaw_quaternion
from langbench.scenes.house import House
from langbench.scenes.physics import MOVE_TOLERANCE, BodySpec, PhysicsWorld
from langbench.world import Catalogue, Category

POSITION_TRIES = 30  # tries per object to find a free spot on its receptacle
GAP = 0.01  # metres kept free between footprints


class SceneReject(str, enum.Enum):
    """Why a scene candidate was dropped."""

    NO_ROOM = "no_room_on_receptacle"
    UNSTABLE = "unstable_after_settling"


@dataclass(frozen=True, slots=True)
class PlacedObject:
    object_id: str
    category: str
    receptacle: str
    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]


@dataclass(frozen=True, slots=True)
class PlacedScene:
    house_id: str
    objects: tuple[PlacedObject, ...]


def resting_half_height(category: Category) -> float:
    """Half the height of the collision shape physics uses, so objects start just touching their support."""
    sx, sy, sz = category.size
    return min(sx, sy, sz) / 2 if category.shape == "sphere" else sz / 2


class _Surface:
    """Free space on one receptacle's support region: the discs already taken."""

    def __init__(self, house: House, receptacle: str, capacity: int) -> None:
        self.placement = house.receptacles[receptacle]
        self.capacity = capacity
        self.discs: list[tuple[float, float, float]] = []

    def try_place(self, radius: float, rng: np.random.Generator) -> tuple[float, float] | None:
        region = self.placement.region
        span_x, span_y = region.half_x - radius, region.half_y - radius
        if len(self.discs) >= self.capacity or span_x <= 0 or span_y <= 0:
            return None
        for _ in range(POSITION_TRIES):
            x, y = rng.uniform(-span_x, span_x), rng.uniform(-span_y, span_y)
            if all(math.hypot(x - ox, y - oy) >= radius + other + GAP for ox, oy, other in self.discs):
                self.discs.append((x, y, radius))
                return x, y
        return None


def _draw_clutter(categories: Sequence[str], count: int, rng: np.random.Generator) -> list[str]:
    return [categories[int(i)] for i in rng.integers(len(categories), size=count)] if categories else []


def sample_scene(
    house: House,
    catalogue: Catalogue,
    requests: Sequence[ObjectRequest],
    clutter_categories: Sequence[str],
    clutter_count: int,
    rng: np.random.Generator,
    physics: PhysicsWorld,
) -> PlacedScene:
    """Requested objects go where the instruction needs them; clutter anywhere with room.

    Raises Rejection(SceneReject.NO_ROOM) when a requested object finds no free spot and
    Rejection(SceneReject.UNSTABLE) when an object drifts or falls while settling. Clutter that
    finds no room is simply left out, so the count of clutter is approximate by design.
    """
    surfaces = {name: _Surface(house, name, catalogue.receptacles[name].capacity) for name in house.receptacles}
    names = sorted(surfaces)
    wanted = [(r.category, r.receptacle) for r in requests for _ in range(r.count)]
    wanted += [(category, None) for category in _draw_clutter(clutter_categories, clutter_count, rng)]
    numbering: Counter[str] = Counter()
    placed: list[tuple[str, str, str, BodySpec]] = []
    for category, receptacle in wanted:
        spec = catalogue.categories[category]
        radius = footprint_radius(spec)
        options = [receptacle] if receptacle else [names[int(i)] for i in rng.permutation(len(names))[:3]]
        for option in options:
            spot = surfaces[option].try_place(radius, rng)
            if spot is not None:
                break
        else:
            if receptacle:
                raise Rejection(SceneReject.NO_ROOM, f"{category} on {receptacle}")
            continue
        where = surfaces[option].placement
        x, y = where.to_world(*spot)
        z = where.region.z + resting_half_height(spec) + 0.001
        yaw = float(rng.uniform(-math.pi, math.pi))
        numbering[category] += 1
        body = BodySpec(category, (round(x, 4), round(y, 4), round(z, 4)), yaw_quaternion(round(yaw, 4)))
        placed.append((f"{category}_{numbering[category]}", category, option, body))
    settled = physics.settle(house, catalogue, [body for *_, body in placed])
    objects = []
    for (object_id, category, receptacle, _), (position, orientation, drift) in zip(placed, settled):
        if drift > MOVE_TOLERANCE:
            raise Rejection(SceneReject.UNSTABLE, f"{object_id} moved {drift:.3f} m")
        objects.append(PlacedObject(object_id, category, receptacle, position, orientation))
    return PlacedScene(house.house_id, tuple(objects))
