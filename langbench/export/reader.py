"""Read an exported directory back as langbench splits: the card stands in for each split's manifest.

validate and the env call these small hooks, so an export root (README.md card, <split>/*.parquet)
or one of its split directories reads like a generated dataset. pyarrow is imported only when a
Parquet file is actually read, so the base install needs nothing new.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

from langbench.episodes import Episode, Manifest, read_shard
from langbench.episodes.discovery import split_directories
from langbench.episodes.shards import episode_line
from langbench.export.card import read_card
from langbench.pipeline.splits import train_splits

PARQUET_SUFFIX = ".parquet"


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


def read_episodes(path: Path) -> Iterator[Episode]:
    """The episodes of a gzip JSONL shard or of an exported Parquet file, by the file's suffix."""
    if path.suffix != PARQUET_SUFFIX:
        return read_shard(path)
    from langbench.export.parquet import read_parquet

    return read_parquet(path)


def episode_lines(path: Path) -> Iterator[bytes]:
    """Each episode of an exported Parquet file as the JSON line a shard would hold."""
    from langbench.export.parquet import read_parquet

    for episode in read_parquet(path):
        yield episode_line(episode)
