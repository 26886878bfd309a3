"""Find the split directories of a dataset: one split directory, or a root holding one per split."""

from __future__ import annotations

from pathlib import Path

from langbench.episodes.shards import MANIFEST, read_manifest
from langbench.errors import ShardError

TRAIN = "train"


def split_directories(directory: Path) -> dict[str, Path]:
    """Split name (as its manifest says) -> directory, train first; a directory with manifest.json is one split."""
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
    return dict(sorted(found.items(), key=lambda item: (item[0] != TRAIN, item[0])))
