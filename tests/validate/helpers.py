"""Write hand-edited episodes as a split directory, so each check can be shown failing."""

from __future__ import annotations

from pathlib import Path

from langbench.episodes import Episode, Manifest, read_manifest, read_shard, write_manifest, write_shard


def load_episodes(directory: Path) -> list[Episode]:
    return [episode for shard in read_manifest(directory).shards for episode in read_shard(directory / shard.file)]


def write_split(directory: Path, split: str, episodes: list[Episode]) -> Path:
    directory.mkdir(parents=True, exist_ok=True)
    for episode in episodes:
        episode.split = split
    info = write_shard(directory / f"{split}-00000.jsonl.gz", episodes)
    write_manifest(directory, Manifest(
        langbench_version="test", split=split, seed=0, episodes=len(episodes), shard_size=len(episodes),
        shards=[info], template_digest="test", catalogue_digest="test",
    ))
    return directory
