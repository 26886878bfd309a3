"""House plans: deterministic, split without overlap, receptacles inside the room and apart, neighbours from geometry."""

from __future__ import annotations

import math
from collections import Counter

from langbench.scenes import HOUSE_SETS, House, Wall, house_set, receptacle_neighbours
from langbench.scenes.house import APPROACH, generate_house, house_by_id
from langbench.world import Catalogue


def _corners(house: House, name: str, front: float = 0.0) -> list[tuple[float, float]]:
    p = house.receptacles[name]
    hx, hy = p.size[0] / 2, p.size[1] / 2
    return [p.to_world(sx * hx, sy) for sx in (-1, 1) for sy in (-hy, hy + front)]


def _separated(a: list[tuple[float, float]], b: list[tuple[float, float]]) -> bool:
    """Axis-aligned rectangles (every yaw is a multiple of 90 degrees) given by corners: disjoint or touching."""
    ax, ay = [c[0] for c in a], [c[1] for c in a]
    bx, by = [c[0] for c in b], [c[1] for c in b]
    return max(ax) <= min(bx) + 1e-9 or max(bx) <= min(ax) + 1e-9 or max(ay) <= min(by) + 1e-9 or max(by) <= min(ay) + 1e-9


def test_library_is_deterministic_and_split_63_21_21(catalogue: Catalogue, houses: tuple[House, ...]) -> None:
    assert len(houses) >= 105
    assert generate_house(catalogue, 17) == houses[17]
    sets = {name: house_set(name, catalogue) for name in HOUSE_SETS}
    assert {name: len(v) for name, v in sets.items()} == {"train": 63, "val": 21, "test": 21}
    ids = [h.house_id for v in sets.values() for h in v]
    assert len(set(ids)) == len(ids) == 105
    assert ids[0] == "house_000" and ids[-1] == "house_104"


def test_every_house_holds_all_receptacles_against_walls_inside_the_room(catalogue: Catalogue, houses: tuple[House, ...]) -> None:
    for house in houses:
        assert set(house.receptacles) == set(catalogue.receptacles)
        for name, p in house.receptacles.items():
            assert p.size == catalogue.receptacles[name].size
            for x, y in _corners(house, name, APPROACH):
                assert -1e-9 <= x <= house.width + 1e-9 and -1e-9 <= y <= house.depth + 1e-9, (house.house_id, name)
            # the back touches (almost) its wall, the front faces away from it
            back_x, back_y = p.to_world(0.0, -p.size[1] / 2)
            distance = {Wall.NORTH: house.depth - back_y, Wall.SOUTH: back_y, Wall.WEST: back_x, Wall.EAST: house.width - back_x}[p.wall]
            assert 0 <= distance < 0.05, (house.house_id, name, distance)
            fx, fy = p.to_world(0.0, 1.0)
            assert math.hypot(fx - house.width / 2, fy - house.depth / 2) < math.hypot(p.x - house.width / 2, p.y - house.depth / 2) + 1.0


def test_receptacles_never_overlap_and_leave_room_to_stand_in_front(houses: tuple[House, ...]) -> None:
    for house in houses:
        names = sorted(house.receptacles)
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                assert _separated(_corners(house, a), _corners(house, b)), (house.house_id, a, b)
                assert _separated(_corners(house, a, APPROACH), _corners(house, b)), (house.house_id, a, b)


def test_layouts_vary_in_walls_orders_and_room_sizes(houses: tuple[House, ...]) -> None:
    fridge_walls = Counter(h.receptacles["fridge"].wall for h in houses)
    assert len(fridge_walls) == 4
    kitchen_orders = {
        tuple(sorted(("fridge", "sink", "left_counter"), key=lambda n: (h.receptacles[n].wall.value, h.receptacles[n].offset)))
        for h in houses
    }
    assert len(kitchen_orders) >= 4
    assert len({(h.width, h.depth) for h in houses}) > 50
    # the twins keep their names honest: the left counter stands left of the right one on a shared wall
    for h in houses:
        left, right = h.receptacles["left_counter"], h.receptacles["right_counter"]
        if left.wall is right.wall:
            assert left.offset < right.offset


def test_neighbours_are_symmetric_and_match_the_geometry(houses: tuple[House, ...]) -> None:
    for house in houses:
        neighbours = receptacle_neighbours(house)
        assert set(neighbours) == set(house.receptacles)
        for name, (left, right) in neighbours.items():
            p = house.receptacles[name]
            viewer_left = (math.cos(p.yaw), math.sin(p.yaw))  # the receptacle's +x, seen from the room
            for other, sign in ((left, 1), (right, -1)):
                if other is None:
                    continue
                q = house.receptacles[other]
                assert q.wall is p.wall
                assert sign * ((q.x - p.x) * viewer_left[0] + (q.y - p.y) * viewer_left[1]) > 0, (house.house_id, name, other)
                # nothing stands between them on that wall
                between = [r for r in house.receptacles.values() if r.wall is p.wall and min(p.offset, q.offset) < r.offset < max(p.offset, q.offset)]
                assert not between
            if left is not None:
                assert neighbours[left][1] == name
            if right is not None:
                assert neighbours[right][0] == name


def test_a_relative_phrase_names_exactly_one_receptacle(houses: tuple[House, ...]) -> None:
    """'The receptacle to the right of X' has one answer, and so does the inverse 'the one X is right of'."""
    for house in houses:
        neighbours = receptacle_neighbours(house)
        for side in (0, 1):
            named = [pair[side] for pair in neighbours.values() if pair[side] is not None]
            assert len(named) == len(set(named))
        wall_runs = Counter(p.wall for p in house.receptacles.values())
        with_neighbours = sum(1 for pair in neighbours.values() if pair != (None, None))
        assert with_neighbours == sum(n for n in wall_runs.values() if n > 1)


def test_a_house_by_its_id_is_the_one_its_set_holds(catalogue: Catalogue) -> None:
    for name in HOUSE_SETS:
        first = house_set(name, catalogue)[0]
        assert house_by_id(first.house_id, catalogue) == first
    assert house_by_id("house_999", catalogue) is None and house_by_id("house_7", catalogue) is None
