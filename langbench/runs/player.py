"""One protocol for every kind of player the harness runs (runs/loop.py), and the adapter of agents.

A player plays one episode of an environment and returns its trajectory record; the loop chooses the
plays, resumes, records and scores. Built-in agents, sandboxed `module:Class` agents and learned
policies are all agents built as `Agent(action_names, rng)` (runs/agents.py): `AgentPlayer` plays them,
one play at a time in order, each split's generator seeded from (seed, split name) as it always was. A
language model is `LLMPlayer` (runs/llm/player.py), many plays in flight at once. A new kind of player
is one subclass of `Player` and one line in runs/players.py.
"""

from __future__ import annotations

import abc
import numbers
import zlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from langbench.env.env import LanguageRearrangementEnv
from langbench.world import Catalogue
from langbench.errors import LangbenchError
from langbench.runs.agents import Agent, AgentFactory, camera_size, is_privileged, is_sealed
from langbench.runs.recording import EpisodeRecorder
from langbench.runs.runlog import Key
from langbench.runs.spec import ModelSettings
from langbench.runs.trajectory import TrajectoryRecord
from langbench.sandbox.process import SandboxedFactory


@dataclass
class Played:
    """A finished play: its record, and the camera frames it sent by digest (saved beside the log)."""

    record: TrajectoryRecord
    frames: dict[str, bytes] = field(default_factory=dict)


class Player(abc.ABC):
    """What the loop needs of any player; everything but `play` has a default that does nothing."""

    name: str = "player"  # what run.json and the report call it (`agent` in the spec)
    seed: int | None = None  # of its random choices, or sent with its requests
    privileged: bool = False  # it is handed the stored plan, goal and subgoals in the reset info
    sealed: bool | None = None  # a user's agent ran sealed (sandbox/seal.py) or not; None: langbench's own
    concurrency: int = 1  # plays in flight at once; 1 plays in order (the records never depend on it)
    prices: tuple[float, float] | None = None  # per million prompt and completion tokens: each split gets a cost
    catalogue: Catalogue | None = None  # the one it reads names with, if any: the loop's environments use it too

    def env_options(self) -> dict[str, Any]:
        """Keyword arguments of `LanguageRearrangementEnv` this player needs (camera size, privileged info)."""
        return {"privileged": self.privileged}

    def model(self) -> ModelSettings | None:
        """A language model's settings for the run spec; None for any other player."""
        return None

    def scrub(self, value: Any) -> Any:
        """An option's value as run.json may hold it (a language model's takes a key out of a URL)."""
        return value

    async def begin(self, finished: Mapping[Key, TrajectoryRecord]) -> None:
        """Before the first split, with the plays the log already holds (a token budget counts what they spent)."""

    def start_split(self, split: str, env: LanguageRearrangementEnv) -> None:
        """Before the split's first play."""

    def skip(self, index: int, repeat: int) -> None:
        """In place of a play the log already holds."""

    @abc.abstractmethod
    async def play(self, env: LanguageRearrangementEnv, index: int, repeat: int) -> Played | None:
        """Play episode `index` of `env` once; None when the play could not finish (a token budget ran out)."""

    def spent(self) -> dict[str, Any] | None:
        """What the run sent and spent, for `--json`'s `run` and run.json; None when there is nothing to say."""
        return None

    async def close(self) -> None:
        """After the last split, also after an error."""


def check_action(value: Any, actions: int, agent: str, episode_id: str, step: int) -> int:
    """The action index an agent returned, or a one-line error naming the agent, the episode and the value."""
    if isinstance(value, numbers.Integral) and not isinstance(value, bool) and 0 <= int(value) < actions:
        return int(value)
    raise LangbenchError(f"agent {agent!r} returned {value!r} at step {step} of episode {episode_id}: "
                         f"act() must return an action index 0..{actions - 1} (the position of the skill in action_names)")


class AgentPlayer(Player):
    """An agent built as `Agent(action_names, rng)` once a split: a baseline, a sandboxed class, a learned policy.

    Each split's generator is seeded (seed, crc32 of the split's name); it builds the agent and draws
    every play's reset seed in play order, a resumed play's too, so a run's records do not depend on
    which plays were resumed before it.
    """

    def __init__(self, factory: AgentFactory, name: str = "agent", seed: int = 0) -> None:
        self.factory, self.name, self.seed = factory, name, seed
        self.privileged, self.sealed, self.rgb_size = is_privileged(factory), is_sealed(factory), camera_size(factory)
        self.rng = np.random.default_rng(seed)
        self.agent: Agent | None = None

    def env_options(self) -> dict[str, Any]:
        """The privileged info it declares, and camera frames at the size it reads them, if it does."""
        camera = {"rgb": True, "rgb_size": self.rgb_size} if self.rgb_size else {}
        return {**super().env_options(), **camera}

    def start_split(self, split: str, env: LanguageRearrangementEnv) -> None:
        self.rng = np.random.default_rng([self.seed, zlib.crc32(split.encode())])
        try:
            self.agent = self.factory(env.action_names, self.rng)
        except TypeError as exc:
            raise LangbenchError(f"cannot build agent {self.name!r} as Agent(action_names, rng): {exc}") from None

    def skip(self, index: int, repeat: int) -> None:
        self.rng.integers(2**31)

    async def play(self, env: LanguageRearrangementEnv, index: int, repeat: int) -> Played:
        assert self.agent is not None, "start_split comes first"
        observation, info = env.reset(seed=int(self.rng.integers(2**31)), options={"episode_index": index})
        self.agent.reset(observation, info)
        recorder = EpisodeRecorder(env, repeat)
        actions, done, step = len(env.action_names), False, 0
        while not done:  # the env truncates at its skill table's budget
            step += 1
            action = check_action(self.agent.act(observation), actions, self.name, info["episode_id"], step)
            observation, reward, terminated, truncated, step_info = env.step(action)
            recorder.step(env.action_names[action], reward, terminated, truncated, step_info)
            done = terminated or truncated
        return Played(recorder.finish())

    async def close(self) -> None:
        if isinstance(self.factory, SandboxedFactory):
            self.factory.close()  # the agent's process group goes now, not at exit
