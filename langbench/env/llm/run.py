"""Evaluate a language model over a dataset: episodes in flight at once, logged, resumable.

Up to `concurrency` episodes wait on the server at the same time (asyncio over one AsyncOpenAI
client), each on its own environment; the environment steps run on the event loop between
requests. Results are collected by episode index, so they do not depend on the concurrency.
"""

from __future__ import annotations

import asyncio
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from langbench.env.actions import action_space_names
from langbench.env.dataset import load_episodes
from langbench.env.env import LanguageRearrangementEnv
from langbench.env.evaluate import EpisodeOutcome, Evaluation, SplitResult, run_settings, select_splits
from langbench.env.llm.client import ChatClient, ClientSettings
from langbench.env.llm.frames import Observation, save_frames
from langbench.env.llm.parser import SkillParser
from langbench.env.llm.prompt import Prompt
from langbench.env.llm.protocols import Protocol, play_episode
from langbench.env.runlog import RunLog
from langbench.world import Catalogue, load_catalogue


@dataclass(frozen=True)
class LLMRun:
    """Everything that decides what a language-model evaluation asks and how it is scored."""

    client: ClientSettings
    protocol: Protocol = Protocol.REPLAN
    prompt: Prompt = Prompt.load(None)
    harder: bool = False
    concurrency: int = 8
    max_episodes: int | None = None
    verify: bool = True
    observation: Observation = Observation.TEXT
    image_history: int = 1  # frames kept in the conversation
    image_size: int = 336  # side of the frames sent, in pixels

    def log_settings(self, base_url: str) -> dict[str, Any]:
        """What run.json records (the system prompt once, as its template); the API key is not a setting and never written."""
        client = asdict(self.client)
        return {
            "agent": "llm", "model": client["model"], "base_url": base_url, "protocol": self.protocol.value,
            "prompt_digest": self.prompt.digest, "prompt": self.prompt.source, "prompt_template": self.prompt.template,
            "temperature": client["temperature"], "seed": client["seed"], "harder": self.harder, "max_episodes": self.max_episodes,
            **({"observation": self.observation.value, "image_history": self.image_history, "image_size": self.image_size}
               if self.observation.sends_frames else {}),
        }


def evaluate_llm(
    data: Path, run: LLMRun, splits: Sequence[str] = (), log_dir: Path | None = None,
    catalogue: Catalogue | None = None, on_episode: Callable[[], None] | None = None,
) -> Evaluation:
    """Evaluate the model on each split of `data` (or those in `splits`); `on_episode` ticks a progress bar."""
    return asyncio.run(_evaluate(data, run, splits, log_dir, catalogue or load_catalogue(), on_episode))


async def _evaluate(data: Path, run: LLMRun, splits: Sequence[str], log_dir: Path | None,
                    catalogue: Catalogue, on_episode: Callable[[], None] | None) -> Evaluation:
    directories = select_splits(data, splits)
    client = ChatClient(run.client)
    log = RunLog(log_dir, run_settings(data, directories, run.log_settings(client.base_url))) if log_dir is not None else None
    evaluation = Evaluation()
    try:
        for name, directory in directories.items():
            evaluation.splits[name] = await _run_split(directory, run, client, catalogue, log, on_episode)
    finally:
        if log is not None:
            log.close()
        await client.close()
    return evaluation


async def _run_split(directory: Path, run: LLMRun, client: ChatClient, catalogue: Catalogue,
                     log: RunLog | None, on_episode: Callable[[], None] | None) -> SplitResult:
    store = load_episodes(directory, run.verify)
    count = min(len(store), run.max_episodes or len(store))
    outcomes: list[EpisodeOutcome | None] = [None] * count  # the whole records go to the log, not to memory
    pending = []
    for index in range(count):
        if log is not None and log.finished:
            episode = store[index]
            record = log.finished.get((episode.split, episode.episode_id, 0))
            if record is not None and record.gave_up is None:  # an abandoned episode is asked again
                outcomes[index] = EpisodeOutcome.of(record)
        if outcomes[index] is None:
            pending.append(index)
        elif on_episode is not None:
            on_episode()
    envs: asyncio.Queue[LanguageRearrangementEnv] = asyncio.Queue()
    for _ in range(min(run.concurrency, len(pending))):
        envs.put_nowait(LanguageRearrangementEnv(store, harder=run.harder, catalogue=catalogue, rgb=run.observation.sends_frames,
                                                 rgb_size=run.image_size, list_objects=run.observation.lists_objects))
    parser = SkillParser(catalogue, action_space_names(catalogue))

    async def play(index: int) -> None:
        env = await envs.get()
        frames: dict[str, bytes] = {}
        try:
            record = await play_episode(env, index, run.protocol, client, run.prompt, parser, run.observation, run.image_history, frames)
        finally:
            envs.put_nowait(env)
        outcomes[index] = EpisodeOutcome.of(record)
        if log is not None:
            save_frames(log.directory, record.split, record.episode_id, frames)
            log.append(record)
        if on_episode is not None:
            on_episode()

    tasks = [asyncio.create_task(play(index)) for index in pending]
    if tasks:
        done, rest = await asyncio.wait(tasks, return_when=asyncio.FIRST_EXCEPTION)
        for task in rest:
            task.cancel()
        await asyncio.gather(*rest, return_exceptions=True)
        for task in tasks:
            if task.done() and not task.cancelled() and task.exception() is not None:
                raise task.exception()  # type: ignore[misc]
    return SplitResult([o for o in outcomes if o is not None])
