"""The episode store: every episode of a split or a root (or its first N), parsed on access, errors that name shard:line."""

from __future__ import annotations

import gzip
import shutil
from pathlib import Path

import pytest

from langbench.env import LanguageRearrangementEnv
from langbench.env.dataset import EpisodeStore, load_episodes
from langbench.episodes import Episode, read_manifest
from langbench.errors import ShardError
from tests.env.helpers import renamed_copy


def test_store_holds_every_episode_in_manifest_order(env_split: Path, env_episodes: list[Episode]) -> None:
    store = load_episodes(env_split)
    assert isinstance(store, EpisodeStore) and len(store) == read_manifest(env_split).episodes
    assert [e.episode_id for e in store] == [e.episode_id for e in env_episodes]
    assert store[-1] == env_episodes[-1] and store[1:3] == env_episodes[1:3]


def test_root_loads_all_splits(env_root: Path, env_split: Path, tmp_path: Path) -> None:
    renamed_copy(env_split, tmp_path / "root" / "a", "rephrasing")
    renamed_copy(env_split, tmp_path / "root" / "b", "context")
    assert len(load_episodes(tmp_path / "root")) == 2 * len(load_episodes(env_root))


def test_bad_line_names_shard_and_line(env_split: Path, tmp_path: Path) -> None:
    copy = tmp_path / "train"
    shutil.copytree(env_split, copy)
    shard = copy / read_manifest(copy).shards[0].file
    lines = gzip.decompress(shard.read_bytes()).splitlines(keepends=True)
    lines[1] = b'{"episode_id": 3}\n'
    shard.write_bytes(gzip.compress(b"".join(lines)))
    with pytest.raises(ShardError, match=rf"{shard.name}: sha256 differs"):
        load_episodes(copy)
    store = load_episodes(copy, verify=False)
    assert store[0].episode_id
    with pytest.raises(ShardError, match=rf"{shard.name}:2"):
        store[1]


def test_small_compiled_cache_still_replays_plans(env_split: Path, env_episodes: list[Episode]) -> None:
    env = LanguageRearrangementEnv(env_split)
    env.cache_size = 2
    for _ in range(2):
        for index, episode in enumerate(env_episodes):
            env.reset(options={"episode_index": index})
            for skill in episode.plan:
                info = env.step(env.action_names.index(skill))[4]
            assert info["success"]
    assert len(env._compiled) == 2


@pytest.mark.parametrize("limit", [0, 3, 4, 5, 12, 50])
def test_the_first_episodes_in_order(small_train: Path, limit: int) -> None:
    everything = EpisodeStore([small_train])
    first = EpisodeStore([small_train], limit=limit)
    assert [e.episode_id for e in first] == [e.episode_id for e in everything][:limit]


def test_no_shard_past_the_limit_is_read(small_train: Path, tmp_path: Path) -> None:
    split = tmp_path / "train"
    shutil.copytree(small_train, split)
    shards = sorted(split.glob("*.jsonl.gz"))
    shards[-1].write_bytes(b"damaged")  # a reader that opened it would fail its sha256 check
    assert len(EpisodeStore([split], limit=4)) == 4
    with pytest.raises(ShardError):
        EpisodeStore([split])
