"""Shared fixtures: a small generated train split, made once per test session."""

from __future__ import annotations

from pathlib import Path

import pytest

from langbench.pipeline.generate import GenerateSettings, generate_split
from langbench.episodes.splits import load_splits


@pytest.fixture(scope="session")
def small_train(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Twelve train episodes in three shards."""
    directory = tmp_path_factory.mktemp("dataset") / "train"
    generate_split(GenerateSettings(load_splits()["train"], episodes=12, seed=7, workers=1, shard_size=4), directory)
    return directory
