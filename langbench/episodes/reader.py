"""Open any dataset a command reads, generated or exported: for an export the card's manifest stands in for manifest.json.

Every command that reads a dataset (validate, stats, evaluate, render, export-pddl) and the env call these
small hooks, so an export root (README.md card, <split>/*.parquet) or one of its split directories reads
like a generated dataset: `dataset_splits` finds the splits, `split_manifest` and `split_shards` say what
each holds, `shard_listing` finds one file's entry, `read_episodes` reads either kind of file as episodes
and `read_lines` as the JSON lines a shard stores (what the env keeps). pyarrow is imported only when a
Parquet file is actually read, so the base install needs nothing new.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TypeVar

from langbench.episodes.card import read_card
from langbench.episodes.discovery import split_directories
from langbench.episodes.names import PARQUET_SUFFIX
from langbench.episodes.schema import Episode, Manifest, ShardInfo
from langbench.episodes.shards import (check_episode_count, episode_line, listed_shards, read_manifest, read_shard,
                                       shard_entry, shard_lines, verified_bytes)
from langbench.episodes.splits import train_splits
from langbench.errors import ShardError

T = TypeVar("T")


def exported_splits(directory: Path) -> dict[str, Path] | None:
    """Split -> directory, in the card's order, for an export root or one of its split directories; else None."""
    metadata = read_card(directory)
    if metadata is not None:
        return {split: directory / split for split in metadata.splits}
    metadata = read_card(directory.parent)
    if metadata is not None and directory.name in metadata.splits:
        return {directory.name: directory}
    return None


def dataset_splits(directory: Path) -> dict[str, Path]:
    """Split -> directory of an export, a dataset root (train splits first) or one split directory."""
    return exported_splits(directory) or split_directories(directory, first=train_splits())


def exported_manifest(directory: Path) -> Manifest | None:
    """The manifest the export card records for this split directory, or None when it is not an exported split."""
    metadata = read_card(directory.parent)
    if metadata is None or directory.name not in metadata.splits:
        return None
    return metadata.splits[directory.name].manifest(directory.name, metadata.action_space)


def split_manifest(directory: Path) -> Manifest:
    """The manifest of one split directory: the export card's record of it, else its manifest.json."""
    return exported_manifest(directory) or read_manifest(directory)


def split_shards(directory: Path, verify: bool = True) -> list[tuple[Path, ShardInfo | None]]:
    """Each file of one split (JSONL shards or exported Parquet), paired with its entry to check it against (None when not verifying)."""
    return listed_shards(directory, verify, exported_manifest(directory))


def shard_listing(path: Path) -> ShardInfo:
    """The entry of one shard or exported Parquet file in the record beside it (manifest.json or the export card)."""
    manifest = exported_manifest(path.parent)
    if manifest is None:
        return shard_entry(path)
    for shard in manifest.shards:
        if shard.file == path.name:
            return shard
    raise ShardError("file is not listed in the export card beside it (--no-verify reads it anyway)", path)


def read_episodes(path: Path, expected: ShardInfo | None = None) -> Iterator[Episode]:
    """The episodes of a gzip JSONL shard or of an exported Parquet file, by the file's suffix.

    With `expected` (its manifest or card entry) the bytes are checked first and the episode count at the end.
    """
    if path.suffix != PARQUET_SUFFIX:
        return read_shard(path, expected)
    return _checked_parquet(path, expected, lambda episode: episode)


def read_lines(path: Path, expected: ShardInfo | None = None) -> Iterator[bytes]:
    """Each episode of a gzip JSONL shard or of an exported Parquet file as the JSON line a shard holds, unparsed.

    With `expected` (its manifest or card entry) the bytes are checked first and the episode count at the end.
    """
    if path.suffix != PARQUET_SUFFIX:
        return shard_lines(path, expected)
    return _checked_parquet(path, expected, episode_line)


def _checked_parquet(path: Path, expected: ShardInfo | None, convert: Callable[[Episode], T]) -> Iterator[T]:
    from langbench.episodes.parquet import read_parquet

    if expected is not None:
        verified_bytes(path, expected)
    count = 0
    for count, episode in enumerate(read_parquet(path), start=1):
        yield convert(episode)
    if expected is not None:
        check_episode_count(path, count, expected)
