"""Which views the camera takes (scenes/views.py): close-ups where the overview draws objects small, planned from poses alone.

Objects are staged on a receptacle (the `stage` fixture of conftest.py); pybullet's segmentation mask
checks what the plan predicts.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import trimesh

from langbench.scenes.camera import HouseCamera
from langbench.scenes.framing import frame
from langbench.scenes.views import MAX_VIEWS, MIN_PIXELS, Boxes, Target, predicted_pixels, silhouette_area
from langbench.world import Catalogue


def test_small_objects_far_apart_get_close_ups_that_draw_each_large(stage: Callable[..., Any], catalogue: Catalogue) -> None:
    receptacles, objects = stage("sofa", "seat", ("strawberry", "plum", "lego", "spoon"), spread=0.95)
    camera = HouseCamera(catalogue, 336)
    try:
        camera.load(receptacles, objects)
        where = {o.id: o.receptacle for o in objects}
        frames = camera.frames("sofa", where, set(), segment=True)
        overview = camera.frame("sofa", where, set(), segment=True)
    finally:
        camera.close()
    assert np.array_equal(frames[0].rgb, overview.rgb) and frames[0].label == "the whole sofa"
    assert 1 < len(frames) <= MAX_VIEWS
    assert all(f.label.startswith("close-up of the sofa, ") for f in frames[1:]), [f.label for f in frames]
    staged = [o.id for o in objects if o.id.startswith("shown_")]
    assert min(overview.pixels().get(o, 0) for o in staged) < MIN_PIXELS  # one frame holding them all is not enough
    best = {o: max(f.pixels().get(o, 0) for f in frames) for o in staged}
    assert min(best.values()) >= MIN_PIXELS, best
    sides = [f.label.rsplit(", ", 1)[1] for f in frames[1:]]
    assert sides == sorted(sides, key=["left", "middle", "right"].index)  # close-ups run left to right


def test_a_closed_container_gets_no_close_ups(stage: Callable[..., Any], catalogue: Catalogue) -> None:
    receptacles, objects = stage("fridge", "shelf_2", ("strawberry", "lego", "plum"), spread=0.95)
    camera = HouseCamera(catalogue, 336)
    try:
        camera.load(receptacles, objects)
        where = {o.id: o.receptacle for o in objects}
        shut, opened = camera.frames("fridge", where, set()), camera.frames("fridge", where, {"fridge"})
    finally:
        camera.close()
    assert len(shut) == 1  # how many views there are must not tell what is inside
    assert len(opened) > 1 and all("fridge" in f.label for f in opened)  # open, the same shelf gets its close-ups


def test_the_views_do_not_depend_on_the_frame_size(stage: Callable[..., Any], catalogue: Catalogue) -> None:
    receptacles, objects = stage("sofa", "seat", ("strawberry", "plum", "lego"), spread=0.95)
    where = {o.id: o.receptacle for o in objects}
    plans = []
    for size in (128, 336):
        camera = HouseCamera(catalogue, size)
        try:
            camera.load(receptacles, objects)
            camera.frames("sofa", where, set())
            plans.append(camera.views("sofa"))
        finally:
            camera.close()
    assert plans[0] == plans[1] and len(plans[0]) > 1


def test_the_pixel_prediction_matches_the_mask(stage: Callable[..., Any], catalogue: Catalogue) -> None:
    receptacles, objects = stage("brown_table", "top", ("padlock", "banana", "plum"))
    camera = HouseCamera(catalogue, 336)
    try:
        camera.load(receptacles, objects)
        where = {o.id: o.receptacle for o in objects}
        camera.frame("brown_table", where, set())  # the bodies where `where` puts them
        shown = sorted(o for o, at in where.items() if at == "brown_table")
        table = next(r for r in receptacles if r.name == "brown_table")
        front = (-math.sin(table.yaw), math.cos(table.yaw))
        solids = camera._solids(table, shown)
        for k, obj in enumerate(shown):
            target = Target(camera._corners(obj), camera._samples(obj), k, lambda d, s, o=obj: camera._area(o, "brown_table", front, d, s))
            for distance in (0.6, 1.2):
                shot = frame(target.corners, front, 45.0, min_distance=distance)
                predicted, drawn = predicted_pixels(target, shot, (45.0, 0.0), solids), camera._draw(shot, segment=True).pixels().get(obj, 0)
                assert abs(predicted - drawn) <= 0.2 * drawn, (obj, distance, predicted, drawn)
    finally:
        camera.close()


def test_silhouettes_and_sight_lines() -> None:
    box = trimesh.creation.box(extents=(1.0, 2.0, 3.0))
    forward, right, up = np.array([0.0, -1.0, 0.0]), np.array([-1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0])
    assert abs(silhouette_area(box.triangles, box.face_normals, forward, right, up) - 3.0) < 0.15  # the 1 x 3 face
    ball = trimesh.creation.icosphere(subdivisions=3, radius=0.5)
    assert abs(silhouette_area(ball.triangles, ball.face_normals, forward, right, up) - math.pi / 4) < 0.05
    wall = Boxes(np.array([[0.0, 1.0, 0.0]]), np.eye(3)[None], np.array([[0.5, 0.05, 0.5]]))
    eye = np.array([0.0, 3.0, 0.0])
    points = np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.5, 0.0]])  # behind the wall, beside it, in front of it
    assert wall.blocked(eye, points).tolist() == [True, False, False]
    assert wall.blocked(eye, points, skip=0).tolist() == [False, False, False]
