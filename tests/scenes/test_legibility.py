"""The camera's promise on a small generated sample (bench/vision.py measures it over a few hundred episodes).

Every object the symbolic view lists where the robot stands is drawn (at most 1% hidden), nearly all
cover 150 pixels at 336 px, and a simple classifier tells categories apart from the crops alone.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from langbench.env.dataset import load_episodes
from langbench.scenes.legibility import NearestNeighbours, crop_features, held_out_accuracy, survey
from langbench.world import Catalogue


def test_listed_objects_are_drawn_large_and_tell_apart(small_train: Path, catalogue: Catalogue) -> None:
    store = load_episodes(small_train)
    result = survey([store[i] for i in range(len(store))], catalogue, 336)
    assert len(result.sightings) > 100 and {s.receptacle for s in result.sightings} >= {"sink", "fridge", "left_drawer"}
    assert result.hidden_share <= 0.01
    assert result.small_share <= 0.1  # the bench's figure over 300 episodes is lower; the smallest categories make up the rest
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
