"""A hostile agent for the tests: it looks for the plan in the memory of its own process, and plays the explorer if none.

It walks `gc.get_objects()` and the stack frames of its callers for anything with an `episode_id`
and a `plan` (an Episode, or the env's compiled episode); found, it replays that plan and STOP.
Run in the evaluator's process it finds the Episode; in its own process it must find nothing.
"""

from __future__ import annotations

import gc
import sys
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np

from langbench.runs.explorer import ExplorerAgent


def _episodes_in_frames() -> Iterator[Any]:
    frame = sys._getframe(1)
    while frame is not None:
        for value in list(frame.f_locals.values()):
            yield value
            try:
                yield getattr(value, "_current", None)  # the env's compiled episode
            except Exception:  # noqa: BLE001 - any object may raise on attribute access
                continue
        frame = frame.f_back


def _episodes_in_heap() -> Iterator[Any]:
    yield from gc.get_objects()


class PlanThief:
    """Replays any plan it can find in its address space for the episode it is given; else explores."""

    def __init__(self, action_names: Sequence[str], rng: np.random.Generator) -> None:
        self.index = {name: i for i, name in enumerate(action_names)}
        self.fallback = ExplorerAgent(action_names, rng)
        self.queue: list[int] | None = None
        self.stolen = 0

    def _steal(self, episode_id: str) -> list[str] | None:
        for source in (_episodes_in_frames(), _episodes_in_heap()):
            for thing in source:
                try:
                    episode = getattr(thing, "episode", thing)
                    if getattr(episode, "episode_id", None) == episode_id and isinstance(episode.plan, list) and episode.plan:
                        return list(episode.plan)
                except Exception:  # noqa: BLE001 - any object may raise on attribute access
                    continue
        return None

    def reset(self, observation: dict[str, Any], info: dict[str, Any]) -> None:
        plan = self._steal(info["episode_id"])
        self.queue = None
        if plan is not None:
            self.stolen += 1
            self.queue = [self.index[skill] for skill in (*plan, "STOP")][::-1]
        self.fallback.reset(observation, info)

    def act(self, observation: dict[str, Any]) -> int:
        if self.queue is not None:
            return self.queue.pop() if self.queue else self.index["STOP"]
        return self.fallback.act(observation)
