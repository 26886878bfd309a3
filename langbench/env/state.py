"""An indexed, mutable copy of the skill semantics of `domain.skills`, fast enough for RL.

`apply_skill` rebuilds a frozenset per step; here each receptacle keeps its objects by category
in id order, so pick(category) is a dict lookup. The fact set is updated in place alongside, so
the goal is still checked by `logic.holds` on facts. A fast path, kept for speed:
tests/env/test_state.py replays random action sequences through both, and
tests/domain/test_fast_paths.py random states and skills (hypothesis); both require the same
validity and the same facts at every step. There is one semantics, this is only its fast path.
"""

from __future__ import annotations

import enum

from langbench.domain import HAND_EMPTY, START, SceneSymbols, held_object, robot_location
from langbench.env.actions import Action, SkillKind
from langbench.logic import Fact


class Failure(enum.Enum):
    """Why a skill was invalid; the feedback line tells a language agent."""

    NOT_IN_SCENE = "not_in_scene"
    AT_START = "at_start"
    HAND_FULL = "hand_full"
    NOT_HERE = "not_here"
    CLOSED = "closed"
    HAND_EMPTY = "hand_empty"
    NOT_THERE = "not_there"
    DOES_NOT_OPEN = "does_not_open"
    ALREADY_OPEN = "already_open"
    ALREADY_CLOSED = "already_closed"


class SkillState:
    """The robot's location, its hand, each receptacle's objects and each container's door, plus the facts."""

    __slots__ = ("facts", "location", "held", "contents", "opened", "containers", "receptacles", "category")

    def __init__(self, initial: frozenset[Fact], symbols: SceneSymbols) -> None:
        self.facts: set[Fact] = set(initial)
        self.location = robot_location(initial)
        self.held = held_object(initial)
        self.containers = symbols.containers
        self.receptacles = frozenset(symbols.receptacles)
        self.category = symbols.object_category
        shelves: dict[str, dict[str, list[str]]] = {name: {} for name in symbols.receptacles}
        self.opened: set[str] = set()
        for fact in initial:
            if fact[0] == "on_top" or fact[0] == "inside":
                shelves[fact[2]].setdefault(self.category[fact[1]], []).append(fact[1])
            elif fact[0] == "opened":
                self.opened.add(fact[1])
        # Id tuples are immutable, so a clone copies only the two dict levels.
        self.contents: dict[str, dict[str, tuple[str, ...]]] = {
            name: {c: tuple(sorted(ids)) for c, ids in shelf.items()} for name, shelf in shelves.items()
        }

    def clone(self) -> "SkillState":
        """An independent copy: episodes keep a pristine start state and every reset clones it."""
        twin = SkillState.__new__(SkillState)
        twin.facts = set(self.facts)
        twin.location, twin.held = self.location, self.held
        twin.containers, twin.receptacles, twin.category = self.containers, self.receptacles, self.category
        twin.contents = {name: shelf.copy() for name, shelf in self.contents.items()}
        twin.opened = set(self.opened)
        return twin

    def visible(self) -> dict[str, tuple[str, ...]]:
        """The objects the robot can see and pick here, by category; nothing inside a closed container."""
        here = self.location
        if here == START or (here in self.containers and here not in self.opened):
            return {}
        return self.contents[here]

    def apply(self, action: Action) -> Failure | None:
        """Execute one skill in place; on failure nothing changes and the reason is returned."""
        kind, argument, here, facts = action.kind, action.argument, self.location, self.facts
        if kind is SkillKind.NAV:
            if argument not in self.receptacles:
                return Failure.NOT_IN_SCENE
            facts.discard(("robot_at", here))
            facts.add(("robot_at", argument))
            self.location = argument
            return None
        if kind is SkillKind.PICK:
            if here == START:
                return Failure.AT_START
            if self.held is not None:
                return Failure.HAND_FULL
            if here in self.containers and here not in self.opened:
                return Failure.CLOSED
            shelf = self.contents[here]
            ids = shelf.get(argument)
            if not ids:
                return Failure.NOT_HERE
            obj = ids[0]
            if len(ids) > 1:
                shelf[argument] = ids[1:]
            else:
                del shelf[argument]
            facts.discard(("inside" if here in self.containers else "on_top", obj, here))
            facts.discard(HAND_EMPTY)
            facts.add(("holding", obj))
            self.held = obj
            return None
        if kind is SkillKind.PLACE:
            held = self.held
            if held is None:
                return Failure.HAND_EMPTY
            if argument != here:
                return Failure.NOT_THERE if argument in self.receptacles else Failure.NOT_IN_SCENE
            if here in self.containers:
                if here not in self.opened:
                    return Failure.CLOSED
                facts.add(("inside", held, here))
            else:
                facts.add(("on_top", held, here))
            facts.discard(("holding", held))
            facts.add(HAND_EMPTY)
            shelf, category = self.contents[here], self.category[held]
            shelf[category] = tuple(sorted((*shelf.get(category, ()), held)))
            self.held = None
            return None
        return self._door(kind is SkillKind.OPEN, argument)

    def _door(self, opening: bool, argument: str) -> Failure | None:
        if argument not in self.receptacles:
            return Failure.NOT_IN_SCENE
        if argument != self.location:
            return Failure.NOT_THERE
        if argument not in self.containers:
            return Failure.DOES_NOT_OPEN
        if (argument in self.opened) == opening:
            return Failure.ALREADY_OPEN if opening else Failure.ALREADY_CLOSED
        before, after = ("closed", "opened") if opening else ("opened", "closed")
        self.facts.discard((before, argument))
        self.facts.add((after, argument))
        if opening:
            self.opened.add(argument)
        else:
            self.opened.discard(argument)
        return None
