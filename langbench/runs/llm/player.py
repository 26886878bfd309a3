"""A language model as a player: episodes in flight at once, repeats with their own seeds, a shared token budget.

Up to `concurrency` episodes wait on the server at the same time (asyncio over one AsyncOpenAI
client), each on its own environment; the environment steps run on the event loop between
requests. With `repeats` K every episode is played K times (runs/loop.py), repeat r asking with seed
`seed + r` (seed 0 when none is given). A reply cache, request and token rates and a token budget are
shared by every episode; when the budget would be passed, the run stops before the request that could
pass it, keeping what finished.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from langbench.env.actions import action_space_names
from langbench.env.env import LanguageRearrangementEnv
from langbench.runs.llm.cache import CacheMode, ReplyCache
from langbench.runs.llm.client import ChatClient, ClientSettings
from langbench.runs.llm.frames import Observation
from langbench.runs.llm.limits import BudgetExhausted, RateLimit, TokenBudget
from langbench.runs.llm.parser import SkillParser
from langbench.runs.llm.prompt import Prompt
from langbench.runs.llm.protocols import Protocol, play_episode
from langbench.runs.player import Played, Player
from langbench.runs.runlog import Key
from langbench.runs.spec import ModelSettings
from langbench.runs.trajectory import TrajectoryRecord
from langbench.world import Catalogue, load_catalogue


@dataclass(frozen=True)
class LLMRun:
    """Everything that decides what a language model is asked and what it may spend (the loop's options aside)."""

    client: ClientSettings
    protocol: Protocol = Protocol.REPLAN
    prompt: Prompt = Prompt.load(None)
    concurrency: int = 8
    repeats: int = 1  # only to choose the seeds: with more than one, repeat r sends seed r when no seed is given
    cache: Path | None = None
    cache_mode: CacheMode = CacheMode.READ_WRITE
    rate: tuple[float | None, float | None] = (None, None)  # requests and tokens per minute
    max_total_tokens: int | None = None
    prices: tuple[float, float] | None = None  # per million prompt and completion tokens
    observation: Observation = Observation.TEXT
    image_history: int = 1  # frames kept in the conversation
    image_size: int = 336  # side of the frames sent, in pixels

    def seed(self, repeat: int) -> int | None:
        """The seed sent with every request of repeat `repeat`."""
        base = self.client.seed
        return base + repeat if base is not None else (repeat if self.repeats > 1 else None)


class LLMPlayer(Player):
    """Plays each episode through the run's protocol (plan or replan) against one OpenAI-compatible server."""

    name = "llm"

    def __init__(self, run: LLMRun, catalogue: Catalogue | None = None, on_note: Callable[[str], None] | None = None) -> None:
        self.run = run
        self.concurrency, self.prices, self.seed = run.concurrency, run.prices, run.client.seed
        self.catalogue = catalogue or load_catalogue()
        self.cache = ReplyCache(run.cache, run.cache_mode) if run.cache is not None else None
        self.budget = TokenBudget(run.max_total_tokens)
        self.client = ChatClient(run.client, self.cache, RateLimit(*run.rate, on_long_wait=on_note), self.budget)
        self.parser = SkillParser(self.catalogue, action_space_names(self.catalogue))
        self.unfinished = 0

    def env_options(self) -> dict[str, Any]:
        return {"rgb_size": self.run.image_size,
                "list_objects": self.run.observation.lists_objects}  # the frames sent are env.views()

    def model(self) -> ModelSettings:
        """What decides the replies (a log directory holding finished episodes keeps these), and where the server was;
        the system prompt once, as its template. The API key is not a setting and never written."""
        run = self.run
        camera = ({"observation": run.observation.value, "image_history": run.image_history, "image_size": run.image_size}
                  if run.observation.sends_frames else {})
        return ModelSettings(model=run.client.model, base_url=self.client.scrub(self.client.base_url), protocol=run.protocol.value,
                             prompt_digest=run.prompt.digest, prompt=run.prompt.source, prompt_template=run.prompt.template,
                             temperature=run.client.temperature, max_tokens=run.client.max_tokens, **camera)

    def scrub(self, value: Any) -> Any:
        """An option's value as run.json may hold it (a key that slipped into a URL taken out)."""
        return self.client.scrub(value) if isinstance(value, str) else value

    async def begin(self, finished: Mapping[Key, TrajectoryRecord]) -> None:
        self.budget.spent = sum(r.prompt_tokens + r.completion_tokens for r in finished.values() if r.gave_up is None)

    async def play(self, env: LanguageRearrangementEnv, index: int, repeat: int) -> Played | None:
        frames: dict[str, bytes] = {}
        try:
            if self.budget.exhausted:
                raise BudgetExhausted
            record = await play_episode(env, index, self.run.protocol, self.client, self.run.prompt, self.parser, self.run.observation,
                                        self.run.image_history, frames, repeat=repeat, seed=self.run.seed(repeat))
        except BudgetExhausted:
            self.unfinished += 1  # not recorded: a rerun with a larger budget plays it
            return None
        return Played(record, frames)

    def spent(self) -> dict[str, Any]:
        return {
            "requests_sent": self.client.sent, "cached_replies": self.cache.hits if self.cache is not None else 0,
            "failed_requests": dict(sorted(self.client.failures.items())), "total_tokens": self.budget.spent,
            "stopped_by_token_budget": self.budget.exhausted, "unfinished": self.unfinished,
        }

    async def close(self) -> None:
        await self.client.close()
