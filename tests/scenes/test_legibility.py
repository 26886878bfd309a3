"""The camera's promise on a small generated sample (bench/vision.py measures it over a few hundred episodes).

Every object the symbolic view lists where the robot stands covers 150 pixels at 336 px in one of
the views the agent receives there (none hidden), with few views, and a simple classifier tells
categories apart from the crops alone.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from langbench.env.dataset import load_episodes
from langbench.scenes.legibility import NearestNeighbours, crop_features, held_out_accuracy, survey
from langbench.scenes.views import MAX_VIEWS, MIN_PIXELS
from langbench.world import Catalogue


def test_listed_objects_are_drawn_large_in_some_view_and_tell_apart(small_train: Path, catalogue: Catalogue) -> None:
    store = load_episodes(small_train)
    result = survey([store[i] for i in range(len(store))], catalogue, 336)
    assert len(result.sightings) > 100 and {s.receptacle for s in result.sightings} >= {"sink", "fridge", "left_drawer"}
    small = [(s.receptacle, s.category, s.pixels) for s in result.sightings if s.pixels < MIN_PIXELS]
    assert not small, small  # every listed object, in its best view
    mean, most = result.views()
    assert most <= MAX_VIEWS and 1.0 < mean < 2.0, (mean, most)  # close-ups where needed, not everywhere
    assert any(s.view > 0 for s in result.sightings)  # some objects are best seen in a close-up
    accuracy, per_category, tested = held_out_accuracy(result)
    assert tested > 50 and accuracy >= 0.75, (accuracy, per_category)  # chance is 1 in 28: the crops carry their category


def test_features_separate_colour_and_shape() -> None:
    rgb = np.zeros((40, 40, 3), np.uint8)
    rgb[:, :] = (200, 30, 30)
    long_bar = np.zeros((40, 40), bool)
    long_bar[18:22, 2:38] = True
    square = np.zeros((40, 40), bool)
    square[10:30, 10:30] = True
    red_bar, red_square = crop_features(rgb, long_bar), crop_features(rgb, square)
    blue = rgb.copy()
    blue[:, :] = (30, 30, 200)
    blue_bar = crop_features(blue, long_bar)
    model = NearestNeighbours.fit(np.stack([red_bar, red_square, blue_bar]), ["screwdriver", "block", "pen"], k=1)
    assert model.predict(np.stack([crop_features(rgb, long_bar), crop_features(blue, long_bar), crop_features(rgb, square)])) == [
        "screwdriver", "pen", "block"]
