"""EpisodeStore(limit=N) holds the first N episodes of its splits, in order, and reads no shard past them."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from langbench.env.dataset import EpisodeStore
from langbench.errors import ShardError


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
