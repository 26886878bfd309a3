"""Baseline agents, and how evaluate finds an agent by name or by "module:Class".

An agent is any class built as `Agent(action_names, rng)` with `reset(observation, info)` called
at the start of each episode and `act(observation) -> int` (an action index) once per step. Agents
see what any policy sees; only a class that sets `privileged = True` (the oracle) is handed the
stored plan, goal and subgoals in the reset info, and a run with one is marked privileged.
A user's class runs in its own process (sandbox/process.py), sealed where the kernel allows (sandbox/seal.py),
so it can read neither the evaluator's memory nor the dataset's files; a privileged one too, so that
nothing it does can change how its run is marked.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Protocol

import numpy as np

from langbench.env.actions import STOP
from langbench.runs.explorer import ExplorerAgent
from langbench.sandbox.process import DEFAULT_STEP_TIMEOUT, AgentProcess, SandboxedFactory, load_agent_class
from langbench.sandbox.seal import Containment
from langbench.errors import LangbenchError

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

    privileged = True  # reads info["plan"]: evaluate hands it the solution and marks the run

    def __init__(self, action_names: Sequence[str], rng: np.random.Generator) -> None:
        self.index = {name: i for i, name in enumerate(action_names)}
        self.queue: list[int] = []

    def reset(self, observation: Observation, info: dict[str, Any]) -> None:
        self.queue = [self.index[skill] for skill in (*info["plan"], STOP)][::-1]

    def act(self, observation: Observation) -> int:
        return self.queue.pop() if self.queue else self.index[STOP]


BASELINES: dict[str, AgentFactory] = {"random": RandomAgent, "oracle": OracleAgent, "explorer": ExplorerAgent}


def agent_factory(spec: str, step_timeout: float | None = DEFAULT_STEP_TIMEOUT, containment: Containment = Containment()) -> AgentFactory:
    """A baseline by name, or any importable "module:Class" built as Class(action_names, rng).

    The module is looked up in the current directory first, as `python -m` would. A class outside
    langbench is loaded and run in its own process (sandbox/process.py) as `containment` says, each
    reset() and act() within `step_timeout` seconds (None: no bound).
    """
    if spec in BASELINES:
        return BASELINES[spec]
    module_name, _, class_name = spec.partition(":")
    if not module_name or not class_name:
        raise LangbenchError(f"unknown agent {spec!r}: use {', '.join(BASELINES)}, llm or module:Class")
    if module_name.partition(".")[0] != "langbench":
        return SandboxedFactory(AgentProcess(spec, step_timeout, containment))
    return load_agent_class(spec)  # type: ignore[return-value]


def is_privileged(factory: AgentFactory) -> bool:
    """Whether the agent declares that it reads the solution (the plan, goal and subgoals)."""
    return getattr(factory, "privileged", False) is True


def camera_size(factory: AgentFactory) -> int | None:
    """The side of the camera frames (`rgb`) the agent reads, when it declares one (a LLaRP run with --observation image)."""
    size = getattr(factory, "rgb_size", None)
    return size if isinstance(size, int) and not isinstance(size, bool) else None


def is_sealed(factory: AgentFactory) -> bool | None:
    """Whether a user's agent ran sealed (sandbox/seal.py); None for langbench's own agents, which run in our process."""
    return factory.sealed if isinstance(factory, SandboxedFactory) else None
