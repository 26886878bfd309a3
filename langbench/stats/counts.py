"""Streaming statistics of a dataset: one pass over the shards, memory bounded by distinct instructions."""

from __future__ import annotations

import statistics
from pathlib import Path
from typing import Any

from langbench.episodes import read_manifest, read_shard


def dataset_stats(directory: Path) -> dict[str, Any]:
    """Episodes, unique instructions and words per instruction (mean, median, max) of one split directory."""
    manifest = read_manifest(directory)
    lengths: list[int] = []
    unique: set[str] = set()
    for shard in manifest.shards:
        for episode in read_shard(directory / shard.file):
            unique.add(episode.instruction)
            lengths.append(len(episode.instruction.split()))
    return {
        "split": manifest.split,
        "episodes": len(lengths),
        "unique_instructions": len(unique),
        "words_mean": round(statistics.fmean(lengths), 3) if lengths else 0.0,
        "words_median": statistics.median(lengths) if lengths else 0,
        "words_max": max(lengths, default=0),
    }
