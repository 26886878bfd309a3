"""The camera shows what the robot should see: objects in the sink's basin, on the fridge's top shelf, in an open drawer.

Objects are put exactly where the furniture models say they rest (scenes/furniture.py; the `stage`
fixture of conftest.py), and pybullet's segmentation mask says how many pixels of each the frame shows.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from langbench.domain import START
from langbench.episodes import ReceptacleState, read_shard
from langbench.scenes import House
from langbench.scenes.camera import HouseCamera
from langbench.scenes.furniture import design
from langbench.scenes.geometry import yaw_quaternion
from langbench.scenes.views import MIN_PIXELS
from langbench.scenes.models import MODELS, visual_model
from langbench.world import Catalogue


@pytest.mark.parametrize(("receptacle", "region", "categories"), [
    ("sink", "basin", ("strawberry", "knife", "apple")),
    ("fridge", "shelf_2", ("plum", "can", "lego")),  # the top shelf
    ("left_drawer", "tray", ("padlock", "spoon", "lemon")),
])
def test_objects_in_basin_top_shelf_and_open_drawer_are_each_seen(stage: Callable[..., Any], catalogue: Catalogue, receptacle: str,
                                                                  region: str, categories: tuple[str, ...]) -> None:
    receptacles, objects = stage(receptacle, region, categories)
    camera = HouseCamera(catalogue, 336)
    try:
        camera.load(receptacles, objects)
        where = {o.id: o.receptacle for o in objects}
        pixels = camera.frame(receptacle, where, {receptacle}, segment=True).pixels()
        shut = camera.frame(receptacle, where, set(), segment=True).pixels() if receptacle != "sink" else {}
    finally:
        camera.close()
    for k, category in enumerate(categories):
        assert pixels.get(f"shown_{category}_{k}", 0) >= MIN_PIXELS, (category, pixels)
        assert shut.get(f"shown_{category}_{k}", 0) == 0  # a closed door hides what is inside


def test_the_screwdriver_is_drawn_longer_than_it_is_tall(stage: Callable[..., Any], catalogue: Catalogue) -> None:
    receptacles, objects = stage("brown_table", "top", ("screwdriver",))
    camera = HouseCamera(catalogue, 336)
    try:
        camera.load(receptacles, objects)
        frame = camera.frame("brown_table", {o.id: o.receptacle for o in objects}, set(), segment=True)
    finally:
        camera.close()
    rows, cols = np.nonzero(frame.mask("shown_screwdriver_0"))
    width, height = cols.max() - cols.min() + 1, rows.max() - rows.min() + 1
    assert width > 3 * height, (width, height)  # 20 cm by 3 cm, not the 3 cm puck the old camera drew


def test_every_category_has_its_own_model_filling_its_catalogue_box(catalogue: Catalogue) -> None:
    assert set(MODELS) == set(catalogue.categories)
    for category in catalogue.categories.values():
        parts = visual_model(category)
        low = np.min([p.mesh.bounds[0] for p in parts], axis=0)
        high = np.max([p.mesh.bounds[1] for p in parts], axis=0)
        assert np.allclose(high - low, category.size, atol=1e-6) and np.allclose(low + high, 0.0, atol=1e-6), category.name
    alike: dict[tuple, list[str]] = {}  # categories of one primitive and about one size must differ in colour
    for name, c in catalogue.categories.items():
        alike.setdefault((c.shape, *(round(v, 2) for v in sorted(c.size))), []).append(name)
    for names in alike.values():
        colours = {visual_model(catalogue.categories[name])[0].colour for name in names}
        assert len(colours) == len(names), names
    assert sum(len(names) > 1 for names in alike.values()) >= 2  # the rule is exercised: apple/orange, ball/peach


INSIDE = ("apple", "can", "lego", "plum")  # small things a fridge shelf or a drawer tray holds


@dataclass(frozen=True)
class Loose:
    id: str
    category: str
    receptacle: str
    position: tuple[float, float, float] = (0.0, 0.0, -10.0)  # out of view until `where` puts it somewhere
    orientation: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)


def at_the_back(receptacles: list[ReceptacleState], catalogue: Catalogue, levels: slice = slice(None)) -> list[Loose]:
    """A small object at the back of some supports (`levels`) of every container: what the old camera framed from behind the door."""
    placed = []
    for r in receptacles:
        if r.kind != "container":
            continue
        cos, sin = math.cos(r.yaw), math.sin(r.yaw)
        for region in design(catalogue.receptacles[r.name]).regions[levels]:
            x, y, z = region.cx, region.cy - 0.8 * region.half_y, region.z + catalogue.categories["lego"].size[2] / 2
            world = (r.position[0] + cos * x - sin * y, r.position[1] + sin * x + cos * y, r.position[2] + z)
            placed.append(Loose(f"{r.name}_back_{region.name}", "lego", r.name, world, yaw_quaternion(r.yaw)))
    return placed


def shut_house(house: House, catalogue: Catalogue) -> list[ReceptacleState]:
    return [ReceptacleState(name=name, kind=catalogue.receptacles[name].kind.value, position=(p.x, p.y, 0.0), yaw=round(p.yaw, 6),
                            size=p.size, opened=False) for name, p in house.receptacles.items()]


@pytest.mark.parametrize("size, every", [(8, 1), (96, 12)], ids=["every house", "every 12th house, large"])
def test_closed_containers_look_the_same_whatever_they_hold_in_every_house(houses: tuple[House, ...], catalogue: Catalogue,
                                                                           size: int, every: int) -> None:
    """Every stand, each container shut: full or empty, the same views (shots, which no frame size changes) and the same bytes."""
    camera = HouseCamera(catalogue, size)
    try:
        for house in houses[::every]:
            receptacles = shut_house(house, catalogue)
            containers = [r.name for r in receptacles if r.kind == "container"]
            loose = [Loose(f"{c}_{k}", category, "hand") for c in containers for k, category in enumerate(INSIDE)]
            objects = [*loose, *at_the_back(receptacles, catalogue)]
            camera.load(receptacles, objects)
            full = {**{o.id: o.id.rsplit("_", 1)[0] for o in loose}, **{o.id: o.receptacle for o in objects[len(loose):]}}
            empty = {o.id: None for o in objects}
            for stand in (START, *house.receptacles):
                seen = [(tuple(v.shot for v in camera.views(stand)), [f.rgb.tobytes() for f in camera.frames(stand, where, set())])
                        for where in (full, empty)]
                assert seen[0] == seen[1], (house.house_id, stand)
    finally:
        camera.close()


def test_a_generated_episode_looks_the_same_with_its_closed_containers_emptied(small_train: Path, catalogue: Catalogue) -> None:
    """The generator's settled poses: removing what a shut container holds changes no picture anywhere."""
    camera = HouseCamera(catalogue, 64)
    checked = 0
    try:
        for episode in read_shard(sorted(small_train.glob("*.jsonl.gz"))[0]):
            shut = {r.name for r in episode.receptacles if r.kind == "container" and not r.opened}
            inside = [o for o in episode.objects if o.receptacle in shut]
            if not inside:
                continue
            pictures = []
            for objects in (episode.objects, [o for o in episode.objects if o.receptacle not in shut]):
                camera.load(episode.receptacles, objects)
                where = {o.id: o.receptacle for o in objects}
                pictures.append([f.rgb.tobytes() for stand in (START, *(r.name for r in episode.receptacles))
                                 for f in camera.frames(stand, where, set())])
            assert pictures[0] == pictures[1], episode.episode_id
            checked += 1
    finally:
        camera.close()
    assert checked >= 1


def inside_box(point: tuple[float, float, float], r: ReceptacleState) -> bool:
    dx, dy = point[0] - r.position[0], point[1] - r.position[1]
    cos, sin = math.cos(r.yaw), math.sin(r.yaw)
    x, y = cos * dx + sin * dy, -sin * dx + cos * dy
    return abs(x) < r.size[0] / 2 and abs(y) < r.size[1] / 2 and r.position[2] < point[2] < r.position[2] + r.size[2]


def test_the_camera_never_stands_inside_a_closed_container(houses: tuple[House, ...], catalogue: Catalogue) -> None:
    """No view of any stand, an object on one shelf of each container, open at the stand or shut, puts the eye in a shut container's box."""
    camera = HouseCamera(catalogue, 8)  # the shots do not depend on the frame size; a small one draws fast
    try:
        for number, house in enumerate(houses):
            receptacles = shut_house(house, catalogue)
            containers = [r for r in receptacles if r.kind == "container"]
            at_open = number % 4 == 0  # the close-ups of an open container's contents take long to plan: a quarter of the houses
            for level in range(3):  # one shelf at a time: the old camera came closest to a lone object
                objects = at_the_back(receptacles, catalogue, slice(level, level + 1))
                camera.load(receptacles, objects)
                for stand in (START, *house.receptacles):
                    for opened in {frozenset({stand} & {c.name for c in containers} if at_open else ()), frozenset()}:
                        camera.frame(stand, {o.id: o.receptacle for o in objects}, opened)  # arranges the bodies as the views see them
                        for view in camera.views(stand):
                            shut = [c.name for c in containers if c.name not in opened and inside_box(view.shot.eye, c)]
                            assert not shut, (house.house_id, stand, level, view.label, shut)
    finally:
        camera.close()


def test_a_closed_container_is_framed_as_furniture_not_a_flat_door(houses: tuple[House, ...], catalogue: Catalogue) -> None:
    """A shut container holding something shows its front among the room: no one colour covers most of the frame."""
    camera = HouseCamera(catalogue, 96)
    try:
        for house in houses[::15]:
            receptacles = shut_house(house, catalogue)
            for level in range(3):
                objects = at_the_back(receptacles, catalogue, slice(level, level + 1))
                camera.load(receptacles, objects)
                for r in receptacles:
                    if r.kind == "container":
                        rgb = camera.frame(r.name, {o.id: o.receptacle for o in objects}, set()).rgb.reshape(-1, 3)
                        _, counts = np.unique(rgb, axis=0, return_counts=True)
                        assert counts.max() < 0.8 * len(rgb), (house.house_id, r.name, level, counts.max() / len(rgb))
    finally:
        camera.close()
