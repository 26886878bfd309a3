"""Baseline agents, and how evaluate finds an agent by name or by "module:Class".

An agent is any class built as `Agent(action_names, rng)` with `reset(observation, info)` called
at the start of each episode and `act(observation) -> int` once per step. Only the oracle reads
the privileged `info["plan"]`; the others see what any policy sees.
"""

from __future__ import annotations

import importlib
import re
from collections.abc import Sequence
from typing import Any, Protocol

import numpy as np

from langbench.env.actions import STOP
from langbench.errors import LangbenchError
from langbench.planning.skills import parse_skill
from langbench.world import Catalogue, load_catalogue

Observation = dict[str, Any]


class Agent(Protocol):
    def reset(self, observation: Observation, info: dict[str, Any]) -> None: ...

    def act(self, observation: Observation) -> int: ...


class AgentFactory(Protocol):
    def __call__(self, action_names: Sequence[str], rng: np.random.Generator) -> Agent: ...


class RandomAgent:
    """Uniform over the whole action space: the floor every learned agent must beat."""

    def __init__(self, action_names: Sequence[str], rng: np.random.Generator) -> None:
        self.actions = len(action_names)
        self.rng = rng

    def reset(self, observation: Observation, info: dict[str, Any]) -> None:
        return None

    def act(self, observation: Observation) -> int:
        return int(self.rng.integers(self.actions))


class OracleAgent:
    """Replays the stored optimal plan, then STOP: the ceiling, and a check that plans and env agree."""

    def __init__(self, action_names: Sequence[str], rng: np.random.Generator) -> None:
        self.index = {name: i for i, name in enumerate(action_names)}
        self.queue: list[int] = []

    def reset(self, observation: Observation, info: dict[str, Any]) -> None:
        self.queue = [self.index[skill] for skill in (*info["plan"], STOP)][::-1]

    def act(self, observation: Observation) -> int:
        return self.queue.pop() if self.queue else self.index[STOP]


def _mentions(text: str, names: dict[str, tuple[str, ...]]) -> list[tuple[int, int, str]]:
    """(start, end, name) of the first mention of each name, in reading order; words match whole."""
    found = []
    for name, phrases in names.items():
        spans = [m.span() for phrase in phrases for m in [re.search(rf"\b{re.escape(phrase)}\b", text)] if m]
        if spans:
            start, end = min(spans)
            found.append((start, end, name))
    return sorted(found)


class ExplorerAgent:
    """Keyword matching on the instruction, then a sweep of the receptacles; no privileged information.

    Categories and receptacles named in the instruction are the targets; the last receptacle named
    (unless it follows "from" or "off") is where objects go. It visits named sources first, then the
    other receptacles in turn, opening closed containers to look inside, carries each target it sees
    to the destination, and STOPs when nothing is left to do. With no object named it opens, closes
    or walks to the receptacles named.
    """

    def __init__(self, action_names: Sequence[str], rng: np.random.Generator, catalogue: Catalogue | None = None) -> None:
        catalogue = catalogue or load_catalogue()
        self.index = {name: i for i, name in enumerate(action_names)}
        self.receptacles = [parse_skill(n)[1] for n in action_names if n.startswith("nav(")]
        self.categories = [parse_skill(n)[1] for n in action_names if n.startswith("pick(")]
        self.containers = [parse_skill(n)[1] for n in action_names if n.startswith("open(")]
        self.category_names = {c: (catalogue.categories[c].noun.lower(), catalogue.categories[c].plural_noun.lower()) for c in self.categories}
        self.receptacle_names = {r: (catalogue.receptacles[r].noun.lower(),) for r in self.receptacles}
        self.surfaces = [r for r in self.receptacles if r not in self.containers]
        self._reset_plan()

    def _reset_plan(self) -> None:
        self.pending: list[str] = []
        self.every = False
        self.destination: str | None = None
        self.order: list[str] = []
        self.explored: set[str] = set()
        self.chores: list[str] = []
        self.last = ""

    def reset(self, observation: Observation, info: dict[str, Any]) -> None:
        self._reset_plan()
        text = observation["instruction"].lower()
        objects = _mentions(text, self.category_names)
        places = _mentions(text, self.receptacle_names)
        self.pending = [name for _, _, name in objects]
        self.every = bool(re.search(r"\ball\b|\bevery\b", text)) or any(
            re.search(rf"\b{re.escape(self.category_names[name][1])}\b", text) for name in self.pending
        )
        named = [name for _, _, name in places]
        sources = [name for start, _, name in places if re.search(r"\b(from|off)( of)?( the)? *$", text[:start])]
        if not self.pending:
            verb = "open" if re.search(r"\bopen\b", text) else "close" if re.search(r"\bclose\b|\bshut\b", text) else None
            targets = [name for name in named if name in self.containers] if verb else named[-1:]
            for name in targets:
                self.chores += [f"nav({name})"] + ([f"{verb}({name})"] if verb else [])
            return
        destinations = [name for name in named if name not in sources]
        spare = [name for name in self.surfaces if name not in named]
        self.destination = destinations[-1] if destinations else (spare or self.surfaces)[0]
        first = [name for name in named if name != self.destination]
        self.order = first + [name for name in self.receptacles if name not in first and name != self.destination]

    def _choose(self, observation: Observation) -> str:
        location = self.receptacles[observation["location"] - 1] if observation["location"] else None
        if self.last.startswith("nav(") and location != parse_skill(self.last)[1]:
            self.explored.add(parse_skill(self.last)[1])
        if self.chores:
            return self.chores.pop(0)
        held = self.categories[observation["holding"] - 1] if observation["holding"] else None
        opened = dict(zip(self.containers, observation["opened"]))
        if held is not None:
            if location != self.destination:
                return f"nav({self.destination})"
            if location in opened and not opened[location]:
                return f"open({location})"
            if not self.every and held in self.pending:
                self.pending.remove(held)
            return f"place({location})"
        if not self.pending:
            return STOP
        if location is not None and location != self.destination:
            if location in opened and not opened[location]:
                return f"open({location})"
            for category in self.pending:
                if observation["visible"][self.categories.index(category)]:
                    return f"pick({category})"
            self.explored.add(location)
        for name in self.order:
            if name not in self.explored:
                return f"nav({name})"
        return STOP

    def act(self, observation: Observation) -> int:
        self.last = self._choose(observation)
        return self.index[self.last]


BASELINES: dict[str, AgentFactory] = {"random": RandomAgent, "oracle": OracleAgent, "explorer": ExplorerAgent}


def agent_factory(spec: str) -> AgentFactory:
    """A baseline by name, or any importable "module:Class" built as Class(action_names, rng)."""
    if spec in BASELINES:
        return BASELINES[spec]
    module_name, _, class_name = spec.partition(":")
    if not module_name or not class_name:
        raise LangbenchError(f"unknown agent {spec!r}: use {', '.join(BASELINES)} or module:Class")
    try:
        factory = getattr(importlib.import_module(module_name), class_name)
    except (ImportError, AttributeError) as exc:
        raise LangbenchError(f"cannot load agent {spec!r}: {exc}") from None
    return factory
