"""Episodes as the env consumes them: read from a dataset directory, compiled once for fast stepping."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from langbench.env.state import SkillState
from langbench.episodes import Episode, read_manifest, read_shard
from langbench.episodes.shards import MANIFEST
from langbench.episodes.symbolic import episode_goal, episode_symbols, initial_facts, text_fact, type_members
from langbench.errors import ShardError
from langbench.logic import Expr, Fact, ground_quantifiers
from langbench.planning.skills import SceneSymbols
from langbench.world import Catalogue


@dataclass(frozen=True, slots=True)
class CompiledEpisode:
    """An episode with its goal grounded once (quantifiers expanded) and its subgoals as fact sets."""

    episode: Episode
    goal: Expr
    initial: frozenset[Fact]
    symbols: SceneSymbols
    subgoals: tuple[frozenset[Fact], ...]
    start: SkillState  # pristine: clone it, never step it


def compile_episode(episode: Episode, catalogue: Catalogue) -> CompiledEpisode:
    initial, symbols = initial_facts(episode), episode_symbols(episode)
    return CompiledEpisode(
        episode=episode,
        goal=ground_quantifiers(episode_goal(episode), type_members(episode, catalogue)),
        initial=initial,
        symbols=symbols,
        subgoals=tuple(frozenset(text_fact(text) for text in step) for step in episode.subgoals),
        start=SkillState(initial, symbols),
    )


def split_directories(directory: Path) -> list[Path]:
    """One split directory (it has a manifest), or every split directory under a dataset root, sorted."""
    if (directory / MANIFEST).is_file():
        return [directory]
    if not directory.is_dir():
        raise ShardError("dataset directory not found", directory)
    splits = sorted(child for child in directory.iterdir() if (child / MANIFEST).is_file())
    if not splits:
        raise ShardError("no manifest.json here nor in any subdirectory: not a langbench dataset", directory)
    return splits


def load_split(directory: Path) -> list[Episode]:
    """Every episode of one split directory, in manifest order."""
    manifest = read_manifest(directory)
    return [episode for shard in manifest.shards for episode in read_shard(directory / shard.file)]


def load_episodes(data: Path | str | Sequence[Episode]) -> list[Episode]:
    """Episodes from a split directory, a dataset root (all its splits), or an in-memory sequence."""
    if isinstance(data, (str, Path)):
        episodes = [episode for split in split_directories(Path(data)) for episode in load_split(split)]
        if not episodes:
            raise ShardError("the dataset holds no episodes", data)
        return episodes
    if not data:
        raise ShardError("no episodes given")
    return list(data)
