"""What the agent perceives: a symbolic view of the state and one line of English feedback.

The symbolic view holds the robot's location (0 = start, then receptacles in catalogue order), the
category it holds (0 = none, then categories in catalogue order), how many objects of each
category it sees where it stands, each container's door (`Door`: open or closed at the container
the robot stands at, UNKNOWN everywhere else), and the receptacles standing immediately `left` and
`right` of where it stands, as seen facing it (same indices as `location`, 0 = none). Only what is
visible from the current receptacle is shown: the agent must go and look, to find objects, to learn
whether a container is open and to learn the layout.
"""

from __future__ import annotations

import enum
from collections.abc import Mapping
from typing import Any

import numpy as np
from gymnasium import spaces

from langbench.domain import START
from langbench.env.actions import Action
from langbench.env.spaces import LanguageText
from langbench.env.state import Failure, SkillState
from langbench.episodes.schema import INSTRUCTION_CHARSET, INSTRUCTION_MAX_LENGTH
from langbench.world import Catalogue

TEXT_LENGTH = INSTRUCTION_MAX_LENGTH  # the one rule for instructions lives with the episode format
CHARSET = INSTRUCTION_CHARSET
Layout = Mapping[str, tuple[str | None, str | None]]  # receptacle -> (left, right), see world.layout


class Door(enum.IntEnum):
    """A container's door as the symbolic view shows it: its state only where the robot stands."""

    CLOSED = 0
    OPEN = 1
    UNKNOWN = 2


_OPEN, _CLOSED = int(Door.OPEN), int(Door.CLOSED)  # plain ints: enum lookups cost a step's worth of time
_NUMBERS = ("no", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten")


def text_space() -> spaces.Text:
    return LanguageText(max_length=TEXT_LENGTH, min_length=0, charset="".join(sorted(CHARSET)))


def listing(phrases: list[str]) -> str:
    """'an apple', 'an apple and a cup', 'an apple, a cup and a knife'."""
    return phrases[0] if len(phrases) == 1 else f"{', '.join(phrases[:-1])} and {phrases[-1]}"


class Observer:
    """Turns a SkillState into observations; every noun and index is computed once per catalogue."""

    def __init__(self, catalogue: Catalogue) -> None:
        self.receptacle_index = {name: i + 1 for i, name in enumerate(catalogue.receptacles)}
        self.receptacle_index[START] = 0
        self.category_index = {name: i for i, name in enumerate(catalogue.categories)}
        self.containers = tuple(name for name, r in catalogue.receptacles.items() if r.opens)
        self.place_noun = {name: f"the {r.noun}" for name, r in catalogue.receptacles.items()}
        self.place_noun[START] = "the start"
        self.one = {name: c.with_article for name, c in catalogue.categories.items()}
        self.many = {name: c.plural_noun for name, c in catalogue.categories.items()}
        self.noun = {name: c.noun for name, c in catalogue.categories.items()}
        self.categories = len(catalogue.categories)
        self.door_slot = {name: i for i, name in enumerate(self.containers)}
        self.doors_unknown = np.full(len(self.containers), int(Door.UNKNOWN), np.int64)

    def space(self) -> dict[str, spaces.Space[Any]]:
        return {
            "instruction": text_space(),
            "feedback": text_space(),
            "location": spaces.Discrete(len(self.receptacle_index)),
            "holding": spaces.Discrete(self.categories + 1),
            "visible": spaces.Box(0, 255, (self.categories,), np.uint8),
            "opened": spaces.MultiDiscrete([len(Door)] * len(self.containers)),
            "left": spaces.Discrete(len(self.receptacle_index)),
            "right": spaces.Discrete(len(self.receptacle_index)),
        }

    def symbolic(self, state: SkillState, layout: Layout) -> dict[str, Any]:
        """The numeric view; `layout` is the episode's neighbours (`world.layout.wall_neighbours`)."""
        visible = np.zeros(self.categories, np.uint8)
        for category, ids in state.visible().items():
            visible[self.category_index[category]] = len(ids)
        held, here = state.held, state.location
        doors = self.doors_unknown.copy()
        slot = self.door_slot.get(here)
        if slot is not None:
            doors[slot] = _OPEN if here in state.opened else _CLOSED
        left, right = layout.get(here, (None, None))
        return {
            "location": self.receptacle_index[state.location],
            "holding": 0 if held is None else self.category_index[state.category[held]] + 1,
            "visible": visible,
            "opened": doors,
            "left": 0 if left is None else self.receptacle_index[left],
            "right": 0 if right is None else self.receptacle_index[right],
        }

    def describe(self, state: SkillState, layout: Layout, objects: bool = True) -> str:
        """'You are at the sink. The fridge stands to its left and nothing to its right. You see an apple.'

        Without `objects` the line leaves out what the robot sees there: an agent given the camera's
        frame must find the objects in the picture. Each sentence comes from one method below, which
        the batched env (env/vector_tables.py) also reads to build its token rows.
        """
        here = state.location
        parts = [self.at(here)]
        if here != START:
            parts.append(self.beside(*layout.get(here, (None, None))))
        if here in state.containers:
            parts.append(self.door(here, here in state.opened))
        if objects and here != START and (here not in state.containers or here in state.opened):
            seen = state.visible()
            things = [self.thing(c, len(ids)) for c, ids in sorted(seen.items())]
            parts.append(f"You see {listing(things)}." if things else self.NOTHING_SEEN)
        if state.held is not None:
            parts.append(self.holding_line(state.category[state.held]))
        return " ".join(parts)

    NOTHING_SEEN = "You see nothing here."

    def at(self, here: str) -> str:
        return f"You are at {self.place_noun[here]}."

    def door(self, container: str, open_: bool) -> str:
        return f"{self.place_noun[container].capitalize()} is {'open' if open_ else 'closed'}."

    def thing(self, category: str, count: int) -> str:
        """'an apple', 'two apples': `count` objects of a category as the feedback line lists them."""
        return self.one[category] if count == 1 else f"{self._count(count)} {self.many[category]}"

    def holding_line(self, category: str) -> str:
        return f"You hold {self.one[category]}."

    def failure(self, action: Action, failure: Failure, state: SkillState) -> str:
        """'pick(knife) failed: no knife here.'"""
        return self.failure_at(action, failure, state.location)

    def failure_at(self, action: Action, failure: Failure, here: str) -> str:
        """The failure line of `action` with the robot at `here`."""
        argument = action.argument
        reason = failure.text.format(
            name=argument.replace("_", " "),
            noun=self.noun.get(argument, argument),
            target=self.place_noun.get(argument, argument),
            here=self.place_noun[here],
        )
        return f"{action.name} failed: {reason}."

    def beside(self, left: str | None, right: str | None) -> str:
        """What stands immediately left and right of the receptacle, as seen facing it."""
        if left is None and right is None:
            return "Nothing stands beside it."
        on_left = "nothing" if left is None else self.place_noun[left]
        on_right = "nothing" if right is None else self.place_noun[right]
        return f"{on_left.capitalize()} stands to its left and {on_right} to its right."

    @staticmethod
    def _count(number: int) -> str:
        return _NUMBERS[number] if number < len(_NUMBERS) else str(number)
