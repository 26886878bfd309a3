"""Write hand-edited episodes as a split directory, so each check can be shown failing."""

from __future__ import annotations

from pathlib import Path

from langbench.episodes import Episode, Manifest, read_manifest, read_shard, write_manifest, write_shard
from langbench.pipeline.seeds import split_key
from langbench.validate.provenance import installed_digests


def load_episodes(directory: Path) -> list[Episode]:
    return [episode for shard in read_manifest(directory).shards for episode in read_shard(directory / shard.file)]


def write_split(directory: Path, split: str, episodes: list[Episode]) -> Path:
    """One shard under `split`, each episode's id and seed record renumbered to its new place, as generate would."""
    directory.mkdir(parents=True, exist_ok=True)
    seed = episodes[0].seed[0] if episodes and episodes[0].seed else 0
    for slot, episode in enumerate(episodes):
        episode.split = split
        episode.episode_id = f"{split}-00000-{slot:05d}"
        episode.seed = [seed, split_key(split), 0, slot, episode.seed[-1] if episode.seed else 0]
    info = write_shard(directory / f"{split}-00000.jsonl.gz", episodes)
    templates, catalogue = installed_digests()
    write_manifest(directory, Manifest(
        langbench_version="test", split=split, seed=seed, episodes=len(episodes), shard_size=len(episodes),
        shards=[info], template_digest=templates, catalogue_digest=catalogue,
    ))
    return directory
