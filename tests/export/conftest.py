"""A small generated dataset (train in two shards, one evaluation split) and its export, made once per session.

The datasets library is kept off the network and out of the user's cache for every test here.
"""

from __future__ import annotations

import os
import socket
from pathlib import Path

import pytest

from langbench.export.publish import export_dataset
from langbench.pipeline.generate import GenerateSettings, generate_split
from langbench.episodes.splits import load_splits

os.environ["HF_DATASETS_OFFLINE"] = "1"
os.environ["HF_HUB_OFFLINE"] = "1"
EVAL_SPLIT = "new_scenes"


@pytest.fixture(scope="session")
def source_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("export_source")
    splits = load_splits()
    generate_split(GenerateSettings(splits["train"], episodes=6, seed=5, workers=1, shard_size=3), root / "train")
    generate_split(GenerateSettings(splits[EVAL_SPLIT], episodes=4, seed=5, workers=1, shard_size=4), root / EVAL_SPLIT)
    return root


@pytest.fixture(scope="session")
def exported(source_root: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("export_out") / "published"
    export_dataset(source_root, out)
    return out


@pytest.fixture()
def hf_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A throwaway cache directory for the datasets library (never ~/.cache), offline, any connection an error."""
    import datasets.config
    import huggingface_hub.constants

    def no_network(*args: object, **kwargs: object) -> None:
        raise AssertionError(f"network access attempted: {args[1:]}")

    monkeypatch.setattr(socket.socket, "connect", no_network)
    monkeypatch.setattr(datasets.config, "HF_HUB_OFFLINE", True)
    monkeypatch.setattr(huggingface_hub.constants, "HF_HUB_OFFLINE", True)
    cache = tmp_path / "hf-cache"
    monkeypatch.setenv("HF_HOME", str(cache))
    monkeypatch.setenv("HF_DATASETS_CACHE", str(cache / "datasets"))
    return cache
