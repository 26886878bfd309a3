"""Probes: the explorer baseline with one thing of the instruction ignored, to measure what a split gives away.

Each probe reads what the explorer reads (runs/explorer.py) except one thing, the skill a split is
meant to test (issue 34): the object words (it carries everything it finds to the receptacle the
instruction names), the direction of a spatial relation (at the anchor it takes a neighbour that
fits the words, preferring one side), the condition (it does one branch without looking), "all"
(it moves one X) or the whole instruction (it flips every container's door). Where a probe has
two ways to ignore (left or right, first or second branch), each is its own probe. What a probe
scores is reachable without the skill; runs/floors.py takes the best per split.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import Any

import numpy as np

from langbench.env.actions import STOP
from langbench.runs.explorer import ExplorerAgent, Observation
from langbench.env.observe import Door

_KIND = re.compile(r"\b(surface|container) to the (?:left|right) of the\b")


class SweepProbe(ExplorerAgent):
    """Ignores the object words: everything it sees anywhere goes to the receptacle the explorer would carry to."""

    def reset(self, observation: Observation, info: dict[str, Any]) -> None:
        super().reset(observation, info)
        walks = [chore for chore in self.chores if chore.startswith("nav(")]
        if self.destination:
            target = next(iter(self.destination.values()))
        elif walks and walks == self.chores:  # nothing named but a place: the described object goes there
            target = walks[-1][4:-1]
            self.chores = []
            self.order = [name for name in self.receptacles if name != target] + [target]
        else:
            return  # a door chore names no object to ignore
        self.branch = None
        self.every = True
        self.pending = list(self.categories)
        self.destination = {category: target for category in self.categories}


class DirectionBlindProbe(ExplorerAgent):
    """Ignores "left" / "right": at the anchor it takes a neighbour of the kind named that is not a named source.

    `prefer` is the side it takes when both neighbours fit (and when neither does).
    """

    prefer = "left"

    def reset(self, observation: Observation, info: dict[str, Any]) -> None:
        super().reset(observation, info)
        kind = _KIND.search(observation["instruction"].lower())
        self.kind = kind.group(1) if kind else None

    def _neighbour(self, observation: Observation, side: str) -> str:
        sides = (self.prefer, "right" if self.prefer == "left" else "left")
        beside = [self.receptacles[int(observation[s]) - 1] for s in sides if observation[s]]
        fitting = [name for name in beside if name not in self.sources
                   and (self.kind is None or (name in self.containers) == (self.kind == "container"))]
        return (fitting or beside or self.receptacles)[0]


class DirectionBlindRightProbe(DirectionBlindProbe):
    prefer = "right"


class FirstBranchProbe(ExplorerAgent):
    """Ignores the condition: it does the branch named first (`branch` 0) without looking at the container."""

    branch_taken = 0

    def reset(self, observation: Observation, info: dict[str, Any]) -> None:
        super().reset(observation, info)
        if self.branch is not None:
            self.pending = [self.branch[2][self.branch_taken]]
            self.branch = None


class SecondBranchProbe(FirstBranchProbe):
    branch_taken = 1


class OneEachProbe(ExplorerAgent):
    """Ignores "all": it moves one object of each category named, as for "the X"."""

    def reset(self, observation: Observation, info: dict[str, Any]) -> None:
        super().reset(observation, info)
        self.every = False


class DoorProbe:
    """Ignores the whole instruction: it walks to every container in turn, flips its door, then STOPs."""

    def __init__(self, action_names: Sequence[str], rng: np.random.Generator) -> None:
        self.index = {name: i for i, name in enumerate(action_names)}
        self.containers = [name[5:-1] for name in action_names if name.startswith("open(")]
        self.receptacles = [name[4:-1] for name in action_names if name.startswith("nav(")]
        self.todo: list[str] = []
        self.walked = False

    def reset(self, observation: Observation, info: dict[str, Any]) -> None:
        self.todo = list(self.containers)
        self.walked = False

    def act(self, observation: Observation) -> int:
        here = self.receptacles[observation["location"] - 1] if observation["location"] else None
        while self.todo:
            container = self.todo[0]
            if here != container and not self.walked:
                self.walked = True
                return self.index[f"nav({container})"]
            self.walked = False
            self.todo.pop(0)
            door = observation["opened"][self.containers.index(container)]
            if door != Door.UNKNOWN:  # at it, so its door is seen; UNKNOWN means it is not in this house
                return self.index[f"close({container})" if door == Door.OPEN else f"open({container})"]
        return self.index[STOP]
