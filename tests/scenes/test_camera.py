"""The camera shows what the robot should see: objects in the sink's basin, on the fridge's top shelf, in an open drawer.

Objects are put exactly where the furniture models say they rest (scenes/furniture.py; the `stage`
fixture of conftest.py), and pybullet's segmentation mask says how many pixels of each the frame shows.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from langbench.scenes.camera import HouseCamera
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
