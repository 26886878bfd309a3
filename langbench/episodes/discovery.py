"""Find the split directories of a dataset: one split directory, or a root holding one per split."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from langbench.episodes.names import MANIFEST, SHARD_RECORD_SUFFIX, SHARD_SUFFIX
from langbench.episodes.shards import read_manifest
from langbench.errors import ShardError


def split_directories(directory: Path, first: Sequence[str] = ()) -> dict[str, Path]:
    """Split name (as its manifest says) -> directory; a directory with manifest.json is one split.

    The splits named in `first` come first, in that order (callers pass the train splits of
    data/splits.yaml, `episodes.splits.train_splits()`), then the others alphabetically.
    """
    if (directory / MANIFEST).is_file():
        return {read_manifest(directory).split: directory}
    if not directory.is_dir():
        raise ShardError("no such directory, so no manifest.json: not a langbench dataset", directory)
    found: dict[str, Path] = {}
    for child in sorted(directory.iterdir()):
        if (child / MANIFEST).is_file():
            split = read_manifest(child).split
            if split in found:
                raise ShardError(f"split {split!r} appears twice (also in {found[split].name})", child)
            found[split] = child
    if not found:
        raise ShardError("no manifest.json here nor in any subdirectory: not a langbench dataset", directory)
    rank = {name: position for position, name in enumerate(first)}
    return dict(sorted(found.items(), key=lambda item: (rank.get(item[0], len(rank)), item[0])))


def holds_shards(directory: Path) -> bool:
    """Whether any shard or shard record of a generate run is in the directory."""
    return any(directory.glob(f"*{SHARD_SUFFIX}")) or any(directory.glob(f".*{SHARD_RECORD_SUFFIX}"))


def unlisted_split_directories(root: Path) -> list[Path]:
    """Subdirectories of a dataset root that hold shards (or shard records) but no manifest.json: unfinished or damaged splits."""
    if (root / MANIFEST).is_file() or not root.is_dir():
        return []
    return [child for child in sorted(root.iterdir())
            if child.is_dir() and not (child / MANIFEST).exists() and holds_shards(child)]
