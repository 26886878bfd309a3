"""Evaluate a language model over a dataset: episodes in flight at once, logged, resumable, repeatable.

Up to `concurrency` episodes wait on the server at the same time (asyncio over one AsyncOpenAI
client), each on its own environment; the environment steps run on the event loop between
requests. Results are collected by (episode, repeat), so they do not depend on the concurrency. With
`repeats` K every episode is played K times, repeat r asking with seed `seed + r` (seed 0 when none is
given). A reply cache, request and token rates and a token budget are shared by every episode; when the
budget would be passed, the run stops before the request that could pass it, keeping what finished.
"""

from __future__ import annotations

import asyncio
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from langbench.env.actions import action_space_names
from langbench.env.dataset import load_episodes
from langbench.env.env import LanguageRearrangementEnv
from langbench.runs.evaluate import EpisodeOutcome, Evaluation, SplitResult, run_settings, select_splits
from langbench.runs.llm.cache import CacheMode, ReplyCache
from langbench.runs.llm.client import ChatClient, ClientSettings
from langbench.runs.llm.frames import Observation, save_frames
from langbench.runs.llm.limits import BudgetExhausted, RateLimit, TokenBudget
from langbench.runs.llm.parser import SkillParser
from langbench.runs.llm.prompt import Prompt
from langbench.runs.llm.protocols import Protocol, play_episode
from langbench.runs.runlog import RunLog
from langbench.world import Catalogue, load_catalogue


@dataclass(frozen=True)
class LLMRun:
    """Everything that decides what a language-model evaluation asks, how it is scored, and what it may spend.

    `options` is the run as the command line gave it (option name -> value); run.json records it so that
    `evaluate --config run.json` repeats the run.
    """

    client: ClientSettings
    protocol: Protocol = Protocol.REPLAN
    prompt: Prompt = Prompt.load(None)
    harder: bool = False
    concurrency: int = 8
    max_episodes: int | None = None
    verify: bool = True
    repeats: int = 1
    cache: Path | None = None
    cache_mode: CacheMode = CacheMode.READ_WRITE
    rate: tuple[float | None, float | None] = (None, None)  # requests and tokens per minute
    max_total_tokens: int | None = None
    prices: tuple[float, float] | None = None  # per million prompt and completion tokens
    options: Mapping[str, Any] = field(default_factory=dict)
    observation: Observation = Observation.TEXT
    image_history: int = 1  # frames kept in the conversation
    image_size: int = 336  # side of the frames sent, in pixels

    def seed(self, repeat: int) -> int | None:
        """The seed sent with every request of repeat `repeat`."""
        base = self.client.seed
        return base + repeat if base is not None else (repeat if self.repeats > 1 else None)

    def log_settings(self, base_url: str) -> dict[str, Any]:
        """What decides the replies and the score (a log directory holding finished episodes keeps these), and where
        the server was; the system prompt once, as its template. The API key is not a setting and never written."""
        return {
            "agent": "llm", "model": self.client.model, "base_url": base_url, "protocol": self.protocol.value,
            "prompt_digest": self.prompt.digest, "prompt": self.prompt.source, "prompt_template": self.prompt.template,
            "temperature": self.client.temperature, "seed": self.client.seed, "max_tokens": self.client.max_tokens,
            "harder": self.harder, "max_episodes": self.max_episodes,
            **({"observation": self.observation.value, "image_history": self.image_history, "image_size": self.image_size}
               if self.observation.sends_frames else {}),
        }


def evaluate_llm(
    data: Path, run: LLMRun, splits: Sequence[str] = (), log_dir: Path | None = None,
    catalogue: Catalogue | None = None, on_episode: Callable[[], None] | None = None, on_note: Callable[[str], None] | None = None,
) -> Evaluation:
    """Evaluate the model on each split of `data` (or those in `splits`); `on_episode` ticks a progress bar, `on_note`
    gets a line to show the user (a rate limit's long wait).

    `Evaluation.run` says what the run sent, read from the cache, and left unfinished (a token budget).
    """
    return asyncio.run(_evaluate(data, run, splits, log_dir, catalogue or load_catalogue(), on_episode, on_note))


@dataclass
class _Run:
    """What every split of one evaluation shares."""

    run: LLMRun
    client: ChatClient
    budget: TokenBudget
    catalogue: Catalogue
    log: RunLog | None
    on_episode: Callable[[], None] | None
    unfinished: int = 0


async def _evaluate(data: Path, run: LLMRun, splits: Sequence[str], log_dir: Path | None,
                    catalogue: Catalogue, on_episode: Callable[[], None] | None, on_note: Callable[[str], None] | None) -> Evaluation:
    directories = select_splits(data, splits)
    cache = ReplyCache(run.cache, run.cache_mode) if run.cache is not None else None
    budget = TokenBudget(run.max_total_tokens)
    client = ChatClient(run.client, cache, RateLimit(*run.rate, on_long_wait=on_note), budget)
    shared = _Run(run, client, budget, catalogue, None, on_episode)
    evaluation = Evaluation(prices=run.prices)
    try:
        if log_dir is not None:
            options = {key: client.scrub(value) if isinstance(value, str) else value for key, value in run.options.items()}
            settings = run_settings(data, directories, run.log_settings(client.scrub(client.base_url)))
            shared.log = RunLog(log_dir, settings, options)
            budget.spent = sum(r.prompt_tokens + r.completion_tokens for r in shared.log.finished.values() if r.gave_up is None)
        for name, directory in directories.items():
            evaluation.splits[name] = await _run_split(directory, shared)
    finally:
        evaluation.run = {
            "requests_sent": client.sent, "cached_replies": cache.hits if cache is not None else 0,
            "failed_requests": dict(sorted(client.failures.items())), "total_tokens": budget.spent,
            "stopped_by_token_budget": budget.exhausted, "unfinished": shared.unfinished,
        }
        if shared.log is not None:
            shared.log.close(evaluation.run)
        await client.close()
    return evaluation


async def _run_split(directory: Path, shared: _Run) -> SplitResult:
    run, log = shared.run, shared.log
    store = load_episodes(directory, run.verify)
    count = min(len(store), run.max_episodes or len(store))
    plays = [(index, repeat) for repeat in range(run.repeats) for index in range(count)]
    outcomes: dict[tuple[int, int], EpisodeOutcome] = {}  # the whole records go to the log, not to memory
    pending = []
    for index, repeat in plays:
        if log is not None and log.finished:
            episode = store[index]
            record = log.finished.get((episode.split, episode.episode_id, repeat))
            if record is not None and record.gave_up is None:  # an abandoned episode is asked again
                outcomes[index, repeat] = EpisodeOutcome.of(record)
        if (index, repeat) not in outcomes:
            pending.append((index, repeat))
        elif shared.on_episode is not None:
            shared.on_episode()
    envs: asyncio.Queue[LanguageRearrangementEnv] = asyncio.Queue()
    for _ in range(min(run.concurrency, len(pending))):
        envs.put_nowait(LanguageRearrangementEnv(store, harder=run.harder, catalogue=shared.catalogue, rgb_size=run.image_size,
                                                 list_objects=run.observation.lists_objects))  # the frames sent are env.views()
    parser = SkillParser(shared.catalogue, action_space_names(shared.catalogue))

    async def play(index: int, repeat: int) -> None:
        env = await envs.get()
        frames: dict[str, bytes] = {}
        try:
            if shared.budget.exhausted:
                raise BudgetExhausted
            record = await play_episode(env, index, run.protocol, shared.client, run.prompt, parser, run.observation,
                                        run.image_history, frames, repeat=repeat, seed=run.seed(repeat))
        except BudgetExhausted:
            shared.unfinished += 1  # not recorded: a rerun with a larger budget plays it
            return
        finally:
            envs.put_nowait(env)
        outcomes[index, repeat] = EpisodeOutcome.of(record)
        if log is not None:
            save_frames(log.directory, record.split, record.episode_id, frames)
            log.append(record)
        if shared.on_episode is not None:
            shared.on_episode()

    await _all(asyncio.create_task(play(index, repeat)) for index, repeat in pending)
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
