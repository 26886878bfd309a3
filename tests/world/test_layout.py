"""Neighbours read off receptacle poses: left and right as seen facing a receptacle, never round a corner."""

from __future__ import annotations

import math

from langbench.scenes import house_library, receptacle_neighbours
from langbench.world import load_catalogue
from langbench.world.layout import wall_neighbours


def test_left_and_right_as_seen_facing_the_wall() -> None:
    # Facing the north wall from the room, west (smaller x) is on the left; yaw pi puts local +x west.
    north = {"a": (1.0, 5.0, math.pi), "b": (2.0, 5.0, math.pi), "c": (3.0, 5.0, math.pi)}
    # Facing the south wall, east is on the left; yaw 0 puts local +x east.
    south = {"d": (1.0, 0.3, 0.0), "e": (2.0, 0.3, 0.0)}
    lone = {"f": (0.3, 2.0, -math.pi / 2)}
    assert wall_neighbours({**north, **south, **lone}) == {
        "a": (None, "b"), "b": ("a", "c"), "c": ("b", None), "d": ("e", None), "e": (None, "d"), "f": (None, None),
    }


def test_receptacles_without_geometry_have_no_neighbours() -> None:
    assert wall_neighbours({"a": (0.0, 0.0, 0.0), "b": (0.0, 0.0, 0.0)}) == {"a": (None, None), "b": (None, None)}


def test_episode_poses_give_the_neighbours_of_the_house_walls() -> None:
    for house in house_library(load_catalogue())[:20]:
        by_wall: dict[str, tuple[str | None, str | None]] = {}
        for wall in {p.wall for p in house.receptacles.values()}:
            run = sorted((p for p in house.receptacles.values() if p.wall is wall), key=lambda p: p.offset)
            for i, p in enumerate(run):
                by_wall[p.name] = (run[i - 1].name if i else None, run[i + 1].name if i + 1 < len(run) else None)
        stored = {name: (p.x, p.y, round(p.yaw, 6)) for name, p in house.receptacles.items()}  # as an episode keeps them
        assert wall_neighbours(stored) == by_wall == receptacle_neighbours(house)
