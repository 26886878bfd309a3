"""A 300-episode train split and a trained BC run, and the LLaRP tests' 40-episode split, made once per session."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from langbench.env.dataset import EpisodeStore
from langbench.env.wrappers import Vocabulary, observer_lexicon
from langbench.learn.train import Algo, TrainSettings, train  # the learn extra, which `make install` installs
from langbench.pipeline.generate import GenerateSettings, generate_split
from langbench.episodes.splits import load_splits
from langbench.world import load_catalogue

EPISODES = 300
torch.set_num_threads(1)  # as `langbench train` runs; threads fighting over a shared machine's cores only slow tiny models


@pytest.fixture(scope="session")
def learn_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A dataset root with a 300-episode train split in three shards."""
    root = tmp_path_factory.mktemp("learn_dataset")
    generate_split(GenerateSettings(load_splits()["train"], episodes=EPISODES, seed=5, workers=1, shard_size=100), root / "train")
    return root


@pytest.fixture(scope="session")
def replay_cache(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("replay_cache")


@pytest.fixture(scope="session")
def bc_run(learn_root: Path, replay_cache: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """BC on all 300 episodes, 40 epochs (about 50,000 samples)."""
    out = tmp_path_factory.mktemp("runs") / "bc"
    train(TrainSettings(Algo.BC, learn_root, out, seed=0, epochs=40, cache=replay_cache))
    return out


@pytest.fixture(scope="session")
def root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 40-episode train split, for the LLaRP tests."""
    root = tmp_path_factory.mktemp("llarp_data")
    generate_split(GenerateSettings(load_splits()["train"], episodes=40, seed=3, workers=1, shard_size=40), root / "train")
    return root


@pytest.fixture(scope="session")
def episodes(root: Path) -> EpisodeStore:
    return EpisodeStore([root / "train"])


@pytest.fixture(scope="session")
def vocabulary(episodes: EpisodeStore) -> Vocabulary:
    return Vocabulary.build((e.instruction for e in episodes), observer_lexicon(load_catalogue()))
