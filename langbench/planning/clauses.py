"""Goal clauses on the compact search state: what each DNF disjunct asks, and a lower bound on its cost.

A compact state is `(robot, held, opened, positions)`: the robot's location index (the
receptacles in scene order, then START), the index of the held object or -1, a bit mask of
the open containers, and per relevant object its receptacle index or HELD. A clause is one
disjunct of the goal's normal form, sorted by what it constrains, so that testing it and
bounding its cost are a few integer comparisons.

The bound counts disjoint kinds of actions that any plan reaching the clause must contain:
one pick per object that has to be held at some time, one place per object that has to be put
down (every picked object but the one left in the hand), one open / close per container that has to change, and one nav per location the robot
must stand at that is not where it stands now, or, when larger, one nav per object carried to its
target plus one per object picked where no carried object is due (the robot comes there with a
free hand, or puts something down that must be picked again). It is admissible; it is zero exactly when the
clause holds, so it doubles as the goal test.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from langbench.domain import START
from langbench.logic import Fact
from langbench.planning.task import Literal

HELD = -1
NOWHERE = -1
IMPOSSIBLE = 1 << 30

State = tuple[int, int, int, tuple[int, ...]]


@dataclass(frozen=True, slots=True)
class Layout:
    """The static part of a scene: receptacle indices and the bit of each container."""

    receptacles: tuple[str, ...]
    container_bit: tuple[int, ...]  # per receptacle index, 0 for surfaces; START last, 0

    @classmethod
    def of(cls, receptacles: tuple[str, ...], containers: frozenset[str]) -> "Layout":
        order = [r for r in receptacles if r in containers]
        bits = tuple(1 << order.index(r) if r in containers else 0 for r in receptacles)
        return cls(receptacles, (*bits, 0))

    @property
    def start(self) -> int:
        return len(self.receptacles)

    def index(self, location: str) -> int:
        return self.start if location == START else self.receptacles.index(location)


@dataclass(frozen=True, slots=True)
class Clause:
    """One conjunction of literals, split by kind; indices refer to the Layout and the object list."""

    moves: tuple[tuple[int, int], ...] = ()  # object must rest at receptacle
    forbid: tuple[tuple[int, int], ...] = ()  # object must not rest at receptacle
    hold: int = NOWHERE  # object that must be held
    unhold: tuple[int, ...] = ()  # objects that must not be held
    hand: bool | None = None  # hand_empty must be True / False
    at: int = NOWHERE
    not_at: tuple[int, ...] = ()
    opened: int = 0  # mask of containers that must be open
    closed: int = 0  # mask of containers that must be closed

    def bound(self, state: State, layout: Layout) -> int:
        """A lower bound on the skills still needed to make the clause true; 0 iff it holds."""
        robot, held, opened, positions = state
        bits = layout.container_bit
        picks: set[int] = set()
        places: set[int] = set()
        visits: set[int] = set()
        targets: set[int] = set()
        carries = 0
        to_open = self.opened & ~opened
        for obj, target in self.moves:
            where = positions[obj]
            if where == target:
                continue
            places.add(obj)
            visits.add(target)
            targets.add(target)
            if where != HELD or robot != target:
                carries += 1
            if bits[target] and not opened & bits[target]:
                to_open |= bits[target]
            if where != HELD:
                picks.add(obj)
        for obj, receptacle in self.forbid:
            if positions[obj] == receptacle:
                picks.add(obj)
        if self.hold != NOWHERE and held != self.hold:
            picks.add(self.hold)
        if held != NOWHERE and (held in self.unhold or self.hand is True or picks):
            places.add(held)  # also when something else must be picked: that needs the hand empty
        for obj in picks:
            where = positions[obj]
            visits.add(where)
            if bits[where] and not opened & bits[where]:
                to_open |= bits[where]
        pick_count = len(picks)
        if self.hand is False and held == NOWHERE and not pick_count:
            pick_count = 1
        # a picked object that need not rest anywhere is still put down, unless it is the one held at the end
        loose = len(picks - places)
        place_count = len(places) + (loose if self.hand is True else max(loose - 1, 0))
        to_close = self.closed & (opened | to_open)
        if to_open | to_close:
            for index, bit in enumerate(bits):
                if bit & (to_open | to_close):
                    visits.add(index)
        if self.at != NOWHERE and self.at != robot:
            visits.add(self.at)  # never START: compile_clause drops such clauses
        visits.discard(robot)
        sources = [positions[obj] for obj in picks if positions[obj] not in targets]
        arrivals = len(sources) - (robot in sources)
        navs = max(len(visits), carries + arrivals)
        if not navs and robot in self.not_at:
            navs = 1
        return pick_count + place_count + to_open.bit_count() + to_close.bit_count() + navs


def compile_clause(
    literals: Iterable[Literal],
    initial: frozenset[Fact],
    layout: Layout,
    objects: dict[str, int],
) -> Clause | None:
    """The clause over compact states, or None when no reachable state other than the start satisfies it.

    A literal on a fact no skill can change (an unknown predicate, on_top of a container, an
    object not in the scene) is decided by the start state; robot_at(start) only holds before
    the first nav.
    """
    moves: dict[int, int] = {}
    forbid, unhold, not_at = [], [], []
    hold, at, opened, closed = NOWHERE, NOWHERE, 0, 0
    hand: bool | None = None
    receptacle = {name: index for index, name in enumerate(layout.receptacles)}
    bits = layout.container_bit
    for literal in literals:
        fact, positive = literal.fact, literal.positive
        name, args = fact[0], fact[1:]
        if name in ("on_top", "inside") and len(args) == 2 and args[0] in objects and args[1] in receptacle \
                and bool(bits[receptacle[args[1]]]) == (name == "inside"):
            obj, where = objects[args[0]], receptacle[args[1]]
            if positive:
                if moves.setdefault(obj, where) != where or hold == obj:
                    return None
            else:
                forbid.append((obj, where))
        elif name == "holding" and len(args) == 1 and args[0] in objects:
            obj = objects[args[0]]
            if positive:
                if hold not in (NOWHERE, obj) or obj in moves:
                    return None
                hold = obj
            else:
                unhold.append(obj)
        elif name == "hand_empty" and not args:
            if hand is not None and hand != positive:
                return None
            hand = positive
        elif name == "robot_at" and len(args) == 1 and (args[0] in receptacle or args[0] == START):
            where = layout.index(args[0])
            if positive:
                if at not in (NOWHERE, where) or where == layout.start:
                    return None
                at = where
            else:
                not_at.append(where)
        elif name in ("opened", "closed") and len(args) == 1 and args[0] in receptacle and bits[receptacle[args[0]]]:
            bit = bits[receptacle[args[0]]]
            if (name == "opened") == positive:
                opened |= bit
            else:
                closed |= bit
        elif (fact in initial) != positive:
            return None
    if opened & closed or at in not_at or hold in unhold or (hold != NOWHERE and hand is True):
        return None
    if any(moves.get(obj) == where for obj, where in forbid):
        return None
    if hand is False and objects and len(set(unhold)) == len(objects):
        return None
    if hand is False and not objects:
        return None
    return Clause(
        tuple(sorted(moves.items())), tuple(forbid), hold, tuple(unhold), hand, at, tuple(not_at), opened, closed,
    )
