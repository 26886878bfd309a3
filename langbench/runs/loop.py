"""The one evaluation loop: every kind of player over the episodes of each split, logged, resumable, repeatable.

For each split the plays are (episode, repeat) for repeat 0..K-1 over the first `max_episodes`
episodes, repeat by repeat. The resume rule, for every player: a play the log holds is read back and
not played again, unless it gave up (the server kept failing), which is played again. A player with
`concurrency` 1 plays in order; with more, that many plays are in flight, each on its own environment,
and the results are collected by play, so they do not depend on the concurrency. Each finished play is
appended to the log as it ends (with its camera frames), and scored (runs/scores.py).
"""

from __future__ import annotations

import asyncio
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from langbench import __version__
from langbench.domain import DOMAIN, Domain
from langbench.env.dataset import load_episodes
from langbench.env.env import LanguageRearrangementEnv
from langbench.episodes.reader import dataset_splits
from langbench.episodes import Episode
from langbench.errors import LangbenchError
from langbench.runs.agents import AgentFactory
from langbench.runs.player import AgentPlayer, Player
from langbench.runs.runlog import RunLog, save_frames, split_digest
from langbench.runs.scores import EpisodeOutcome, Evaluation, SplitResult
from langbench.runs.spec import RunSpec
from langbench.world import Catalogue, load_catalogue


def select_splits(data: Path, names: Sequence[str] = ()) -> dict[str, Path]:
    """The split directories of a dataset root, an export or one split directory, restricted to `names` if given."""
    directories = dataset_splits(data)
    unknown = [name for name in names if name not in directories]
    if unknown:
        raise LangbenchError(f"no split {', '.join(map(repr, unknown))} here; it holds {', '.join(directories)}", data)
    return {name: path for name, path in directories.items() if not names or name in names}


def evaluate(
    data: Path, player: Player, splits: Sequence[str] = (), max_episodes: int | None = None, harder: bool = False,
    repeats: int = 1, verify: bool = True, log_dir: Path | None = None, catalogue: Catalogue | None = None,
    options: dict[str, Any] | None = None, on_play: Callable[[], None] | None = None,
) -> Evaluation:
    """Evaluate `player` on a dataset root (each split subdirectory, or those named in `splits`) or one split directory.

    `verify` checks every shard against its manifest first (sha256, episode count). `log_dir` writes
    run.json (the spec, and `options`, the command line in `--config` form) and one trajectory record per
    play there, and resumes a run it holds. `on_play` ticks once per play, played or read back.
    """
    return asyncio.run(_evaluate(data, player, splits, max_episodes, harder, repeats, verify, log_dir,
                                 catalogue or player.catalogue or load_catalogue(), options, on_play))


def evaluate_dataset(data: Path, factory: AgentFactory, agent_name: str = "agent", seed: int = 0, **options: Any) -> Evaluation:
    """An agent class or factory built as `Agent(action_names, rng)` through the loop (`AgentPlayer`), with `evaluate`'s options."""
    return evaluate(data, AgentPlayer(factory, agent_name, seed), **options)


def play_split(name: str, episodes: Sequence[Episode], player: Player, harder: bool = False, catalogue: Catalogue | None = None,
               log: RunLog | None = None, domain: Domain = DOMAIN) -> SplitResult:
    """Every episode of `episodes` once, in order, as split `name`, under the skill table `domain` (the floors' probes,
    tests): no dataset directory needed."""
    return asyncio.run(_play_split(name, episodes, len(episodes), 1, player, harder, catalogue or load_catalogue(), log, None, domain))


async def _evaluate(data: Path, player: Player, splits: Sequence[str], max_episodes: int | None, harder: bool, repeats: int,
                    verify: bool, log_dir: Path | None, catalogue: Catalogue, options: dict[str, Any] | None,
                    on_play: Callable[[], None] | None) -> Evaluation:
    evaluation = Evaluation(privileged=player.privileged, sealed=player.sealed, prices=player.prices)
    log = None
    try:
        directories = select_splits(data, splits)
        if log_dir is not None:
            spec = RunSpec(agent=player.name, harder=harder, seed=player.seed, privileged=player.privileged, sealed=player.sealed,
                           repeats=repeats, max_episodes=max_episodes, data=str(data.resolve()),
                           dataset={name: split_digest(path) for name, path in directories.items()},
                           langbench_version=__version__, model=player.model())
            log = RunLog(log_dir, spec, {key: player.scrub(value) for key, value in (options or {}).items()})
        await player.begin(log.finished if log is not None else {})
        for name, directory in directories.items():
            store = load_episodes(directory, verify)
            count = min(len(store), max_episodes or len(store))
            evaluation.splits[name] = await _play_split(name, store, count, repeats, player, harder, catalogue, log, on_play)
    finally:
        evaluation.run = player.spent()
        if log is not None:
            log.close(evaluation.run)
        await player.close()
    return evaluation


async def _play_split(name: str, store: Sequence[Episode], count: int, repeats: int, player: Player, harder: bool, catalogue: Catalogue,
                      log: RunLog | None, on_play: Callable[[], None] | None, domain: Domain = DOMAIN) -> SplitResult:
    plays = [(index, repeat) for repeat in range(repeats) for index in range(count)]
    outcomes: dict[tuple[int, int], EpisodeOutcome] = {}  # the whole records go to the log, not to memory
    envs: asyncio.Queue[LanguageRearrangementEnv] = asyncio.Queue()
    options = {"catalogue": catalogue, "domain": domain, **player.env_options()}
    for _ in range(max(1, min(player.concurrency, len(plays)))):
        envs.put_nowait(LanguageRearrangementEnv(store, harder=harder, **options))
    first = envs.get_nowait()
    player.start_split(name, first)
    envs.put_nowait(first)

    async def play(index: int, repeat: int) -> None:
        env = await envs.get()
        try:
            played = await player.play(env, index, repeat)
        finally:
            envs.put_nowait(env)
        if played is None:
            return
        outcomes[index, repeat] = EpisodeOutcome.of(played.record)
        if log is not None:
            save_frames(log.directory, played.record.split, played.record.episode_id, played.frames)
            log.append(played.record)
        if on_play is not None:
            on_play()

    finished = log.finished if log is not None else {}
    pending = []
    try:
        for index, repeat in plays:
            record = finished.get((store[index].split, store[index].episode_id, repeat)) if finished else None
            if record is not None and record.gave_up is None:
                outcomes[index, repeat] = EpisodeOutcome.of(record)
                player.skip(index, repeat)
                if on_play is not None:
                    on_play()
            elif player.concurrency == 1:
                await play(index, repeat)  # in order: the player's generator draws play by play
            else:
                pending.append((index, repeat))
        await _all(asyncio.create_task(play(index, repeat)) for index, repeat in pending)
    finally:
        while not envs.empty():
            envs.get_nowait().close()
    return SplitResult([outcomes[key] for key in plays if key in outcomes])


async def _all(started: Any) -> None:
    """Await every task; on the first error (or a cancel: Ctrl-C) cancel the rest, retrieve every outcome, re-raise."""
    tasks = list(started)
    if not tasks:
        return
    try:
        await asyncio.wait(tasks, return_when=asyncio.FIRST_EXCEPTION)
    finally:
        for task in tasks:
            task.cancel()
        results = await asyncio.gather(*tasks, return_exceptions=True)  # every exception retrieved: none "never retrieved"
    errors = [r for r in results if isinstance(r, BaseException) and not isinstance(r, asyncio.CancelledError)]
    if errors:
        raise errors[0]
