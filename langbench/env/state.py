"""An indexed, mutable state that runs the standard skills fast enough for RL: the env steps it.

The reference `domain.attempt_skill` reads the skill table at every step and rebuilds a frozenset;
here each receptacle keeps its objects by category in id order, so pick(category) is a dict lookup.
The fact set is updated in place alongside, so the goal is still checked by `logic.holds` on facts.
A skill whose table entry is not the standard one (a copy of the table that changes or adds a
skill) runs through `attempt_skill` instead. A fast path, kept for speed (5 us a random skill against
80 us through the table; bench/env.py steps about 30,000 a second):
tests/env/test_state.py replays random action sequences through both, and
tests/domain/test_fast_paths.py random states and skills (hypothesis); both require the same
failure and the same facts at every step. There is one semantics, this is only its fast path.
"""

from __future__ import annotations

from collections.abc import Callable

from langbench.domain import DOMAIN, HAND_EMPTY, START, Domain, Failure, SceneSymbols, attempt_skill, held_object, robot_location
from langbench.logic import Fact


class SkillState:
    """The robot's location, its hand, each receptacle's objects and each container's door, plus the facts."""

    __slots__ = ("facts", "location", "held", "contents", "opened", "containers", "receptacles", "category", "symbols", "domain", "fast")

    def __init__(self, initial: frozenset[Fact], symbols: SceneSymbols, domain: Domain = DOMAIN) -> None:
        self.symbols, self.domain = symbols, domain
        self.containers = symbols.containers
        self.receptacles = frozenset(symbols.receptacles)
        self.category = symbols.object_category
        self.fast = _DEFAULT_FAST if domain is DOMAIN else _fast_paths(domain)
        self._index(initial)

    def _index(self, facts: frozenset[Fact]) -> None:
        self.facts: set[Fact] = set(facts)
        self.location = robot_location(facts)
        self.held = held_object(facts)
        shelves: dict[str, dict[str, list[str]]] = {name: {} for name in self.symbols.receptacles}
        self.opened: set[str] = set()
        for fact in facts:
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
        twin.symbols, twin.domain, twin.fast = self.symbols, self.domain, self.fast
        twin.contents = {name: shelf.copy() for name, shelf in self.contents.items()}
        twin.opened = set(self.opened)
        return twin

    def visible(self) -> dict[str, tuple[str, ...]]:
        """The objects the robot can see and pick here, by category; nothing inside a closed container."""
        here = self.location
        if here == START or (here in self.containers and here not in self.opened):
            return {}
        return self.contents[here]

    def apply(self, verb: str, argument: str) -> Failure | None:
        """Execute one skill in place; on failure nothing changes and the reason is returned."""
        run = self.fast.get(verb)
        if run is not None:
            return run(self, argument)
        outcome = attempt_skill(frozenset(self.facts), f"{verb}({argument})", self.symbols, self.domain)
        if isinstance(outcome, Failure):
            return outcome
        self._index(outcome)
        return None

    def _nav(self, argument: str) -> Failure | None:
        if argument not in self.receptacles:
            return Failure.NOT_IN_SCENE
        self.facts.discard(("robot_at", self.location))
        self.facts.add(("robot_at", argument))
        self.location = argument
        return None

    def _pick(self, argument: str) -> Failure | None:
        here, facts = self.location, self.facts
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

    def _place(self, argument: str) -> Failure | None:
        held, here, facts = self.held, self.location, self.facts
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

    def _open(self, argument: str) -> Failure | None:
        return self._door(True, argument)

    def _close(self, argument: str) -> Failure | None:
        return self._door(False, argument)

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


# The fast path of each standard skill; a skill whose row differs from the standard one (or any, when the kinds do) uses attempt_skill.
_FAST: dict[str, Callable[[SkillState, str], Failure | None]] = {
    "nav": SkillState._nav, "pick": SkillState._pick, "place": SkillState._place, "open": SkillState._open, "close": SkillState._close,
}


def _fast_paths(domain: Domain) -> dict[str, Callable[[SkillState, str], Failure | None]]:
    return {name: run for name, run in _FAST.items() if name in domain.standard_skills}


_DEFAULT_FAST = _fast_paths(DOMAIN)  # computed once: every episode's state uses it
