"""Episodes as the env consumes them: held compressed, parsed on demand, compiled once for fast stepping.

A pydantic Episode takes about 65 KB in memory, so 150,000 train episodes would not fit; the
store keeps each one as its zlib-compressed JSON line (about 2 KB) and parses it when an episode
is reset, which costs a few milliseconds the env's bounded compiled cache then saves.
"""

from __future__ import annotations

import zlib
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import overload

import orjson

from langbench.domain import DOMAIN, Domain, SceneSymbols, goal_objects, text_fact
from langbench.env.state import SkillState
from langbench.episodes import Episode
from langbench.episodes.reader import dataset_splits, read_lines, split_shards
from langbench.episodes.shards import parse_episode
from langbench.episodes.symbolic import episode_goal, episode_symbols, initial_facts, type_members
from langbench.errors import ShardError
from langbench.logic import Expr, Fact, ground_quantifiers
from langbench.world import Catalogue
from langbench.world.layout import Neighbours, wall_neighbours


@dataclass(frozen=True, slots=True)
class CompiledEpisode:
    """An episode with its goal grounded once (quantifiers expanded) and its subgoals as fact sets."""

    episode: Episode
    goal: Expr
    initial: frozenset[Fact]
    symbols: SceneSymbols
    subgoals: tuple[frozenset[Fact], ...]
    start: SkillState  # pristine: clone it, never step it
    layout: Neighbours  # receptacle -> (left, right) as seen facing it, from the stored poses
    named: frozenset[str]  # what the grounded goal mentions: moving any other object disturbs it


def compile_episode(episode: Episode, catalogue: Catalogue, domain: Domain = DOMAIN) -> CompiledEpisode:
    initial, symbols = initial_facts(episode), episode_symbols(episode)
    goal = ground_quantifiers(episode_goal(episode), type_members(episode, catalogue))
    return CompiledEpisode(
        episode=episode,
        goal=goal,
        initial=initial,
        symbols=symbols,
        subgoals=tuple(frozenset(text_fact(text) for text in step) for step in episode.subgoals),
        start=SkillState(initial, symbols, domain),
        layout=wall_neighbours({r.name: (r.position[0], r.position[1], r.yaw) for r in episode.receptacles}),
        named=goal_objects(goal),
    )


class EpisodeStore(Sequence[Episode]):
    """The episodes of one or more split directories as compressed JSON lines, parsed on access."""

    def __init__(self, directories: Sequence[Path], verify: bool = True, limit: int | None = None) -> None:
        """`verify` checks each shard's sha256 and episode count against its manifest before keeping it;
        `limit` keeps only the first episodes (a training run on the first N), reading no shard past them."""
        self._lines: list[bytes] = []
        self._where: list[tuple[Path, int]] = []
        for path, expected in (shard for directory in directories for shard in split_shards(directory, verify)):
            if limit is not None and len(self._lines) >= limit:
                break
            for number, line in enumerate(read_lines(path, expected), start=1):
                self._lines.append(zlib.compress(line, 1))
                self._where.append((path, number))
        if limit is not None:
            del self._lines[limit:], self._where[limit:]

    def __len__(self) -> int:
        return len(self._lines)

    @overload
    def __getitem__(self, index: int) -> Episode: ...

    @overload
    def __getitem__(self, index: slice) -> list[Episode]: ...

    def __getitem__(self, index: int | slice) -> Episode | list[Episode]:
        if isinstance(index, slice):
            return [self[i] for i in range(*index.indices(len(self)))]
        path, number = self._where[index]
        return parse_episode(zlib.decompress(self._lines[index]), f"{path}:{number}")

    def __iter__(self) -> Iterator[Episode]:
        return (self[i] for i in range(len(self)))

    def find(self, episode_ids: set[str]) -> dict[str, Episode]:
        """The episodes with these ids, parsing only those (the others' ids are read off their JSON)."""
        found = {}
        for index, line in enumerate(self._lines):
            if orjson.loads(zlib.decompress(line)).get("episode_id") in episode_ids:
                episode = self[index]
                found[episode.episode_id] = episode
        return found


def load_episodes(data: Path | str | Sequence[Episode], verify: bool = True) -> Sequence[Episode]:
    """Episodes from a split directory, a dataset root (all its splits), an export, or an in-memory sequence.

    Shards read from disk are checked against their manifests (an export's card) unless `verify` is False.
    """
    if isinstance(data, (str, Path)):
        episodes: Sequence[Episode] = EpisodeStore(list(dataset_splits(Path(data)).values()), verify)
    else:
        episodes = data
    if not episodes:
        raise ShardError("the dataset holds no episodes", data if isinstance(data, (str, Path)) else None)
    return episodes
