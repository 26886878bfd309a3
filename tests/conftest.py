"""Shared fixtures: small generated splits, each made once per test session (and only when a test asks for it)."""

from __future__ import annotations

from pathlib import Path

import pytest

from langbench.env.dataset import EpisodeStore
from langbench.episodes import Episode
from langbench.pipeline.generate import GenerateSettings, generate_split
from langbench.episodes.splits import load_splits


@pytest.fixture(scope="session")
def small_train(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Twelve train episodes in three shards."""
    directory = tmp_path_factory.mktemp("dataset") / "train"
    generate_split(GenerateSettings(load_splits()["train"], episodes=12, seed=7, workers=1, shard_size=4), directory)
    return directory


@pytest.fixture(scope="session")
def env_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A dataset root holding one train split of ten episodes in two shards."""
    root = tmp_path_factory.mktemp("env_dataset")
    generate_split(GenerateSettings(load_splits()["train"], episodes=10, seed=11, workers=1, shard_size=5), root / "train")
    return root


@pytest.fixture(scope="session")
def env_split(env_root: Path) -> Path:
    return env_root / "train"


@pytest.fixture(scope="session")
def env_episodes(env_split: Path) -> list[Episode]:
    return list(EpisodeStore([env_split]))


@pytest.fixture(scope="session")
def all_x_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A dataset root holding twelve multiple-objects ("all the X") episodes."""
    root = tmp_path_factory.mktemp("all_x")
    generate_split(GenerateSettings(load_splits()["multiple_objects"], episodes=12, seed=5, workers=1, shard_size=12), root / "multiple_objects")
    return root
