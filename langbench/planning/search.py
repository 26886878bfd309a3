"""Optimal search over the agent's own skills: pyperplan's A* on compact states with the admissible clause bound.

The search expands exactly the skills of the standard skill table (domain/table.py) with their
semantics (pick(category) takes the accessible instance with the smallest id), so every plan it returns
is a skill sequence the environment executes as found. Only relevant objects are tracked
(planning/task.py explains why the rest cannot matter). Two receptacles that no goal literal
names, that hold no tracked object and are alike (both surfaces, or containers in the same
state) lead to states that differ only by renaming them, so one nav stands for both.
`SkillTask.successors` is a fast path of the table's transitions on compact states, kept for speed
(median 0.5 ms an episode against 147 ms for the table's STRIPS task under pyperplan's LM-cut, on 66
episodes of every split); solve() takes it only for the standard table. tests/domain/test_fast_paths.py checks it against the reference
`domain.attempt_skill` on random states (hypothesis).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

from pyperplan.search import astar_search
from pyperplan.search.searchspace import SearchNode

from langbench.domain import Domain, SceneSymbols, held_object, robot_location
from langbench.logic import Fact
from langbench.planning.clauses import HELD, IMPOSSIBLE, NOWHERE, Clause, Layout, State, compile_clause
from langbench.planning.task import Literal


SEARCHED = frozenset({"nav", "pick", "place", "open", "close"})  # the skills `successors` expands


def searchable(domain: Domain) -> bool:
    """Whether the compact search plans for this table: it has the standard rows of the searched skills and no other."""
    return set(domain.by_name) <= SEARCHED & domain.standard_skills


@lru_cache(maxsize=256)
def scene_layout(receptacles: tuple[str, ...], containers: frozenset[str]) -> Layout:
    """The static part of the task, shared by every episode of the same house."""
    return Layout.of(receptacles, containers)


@dataclass(frozen=True, slots=True)
class SkillTask:
    """A goal as clauses over the compact states of one scene, ready to search."""

    layout: Layout
    objects: tuple[str, ...]  # tracked objects, sorted by id (the order pick() breaks ties in)
    categories: tuple[str, ...]  # per tracked object
    clauses: tuple[Clause, ...]
    named: frozenset[int]  # receptacle indices some goal literal names
    start: State

    @classmethod
    def build(
        cls,
        clauses: Sequence[frozenset[Literal]],
        initial: frozenset[Fact],
        symbols: SceneSymbols,
        objects: Sequence[str],
    ) -> "SkillTask":
        layout = scene_layout(symbols.receptacles, symbols.containers)
        held = held_object(initial)
        if held is not None:  # a full hand blocks every pick: its object, and so its category, matters
            category = symbols.object_category[held]
            objects = [*objects, *(o for o, c in symbols.object_category.items() if c == category)]
        tracked = tuple(sorted(set(objects)))
        index = {obj: i for i, obj in enumerate(tracked)}
        where: dict[str, int] = {}
        for fact in initial:
            if fact[0] in ("on_top", "inside") and fact[1] in index:
                where[fact[1]] = layout.index(fact[2])
        opened = 0
        for fact in initial:
            if fact[0] == "opened" and fact[1] in symbols.containers:
                opened |= layout.container_bit[layout.index(fact[1])]
        start = (
            layout.index(robot_location(initial)),
            index[held] if held in index else NOWHERE,
            opened,
            tuple(where.get(obj, HELD) for obj in tracked),
        )
        compiled = [compile_clause(clause, initial, layout, index) for clause in clauses]
        names = {arg for clause in clauses for literal in clause for arg in literal.fact[1:]}
        named = frozenset(i for i, name in enumerate(layout.receptacles) if name in names)
        return cls(
            layout, tracked, tuple(symbols.object_category[obj] for obj in tracked),
            tuple(dict.fromkeys(c for c in compiled if c is not None)), named, start,
        )

    def heuristic(self, state: State) -> int:
        layout = self.layout
        return min((clause.bound(state, layout) for clause in self.clauses), default=IMPOSSIBLE)

    def successors(self, state: State) -> list[tuple[str, State]]:
        """Every valid skill that changes the state, with the state it leads to."""
        robot, held, opened, positions = state
        layout = self.layout
        bits = layout.container_bit
        result: list[tuple[str, State]] = []
        occupied = set(positions)
        alike: set[tuple[int, bool]] = set()
        for target, name in enumerate(layout.receptacles):
            if target == robot:
                continue
            if target not in self.named and target not in occupied:
                kind = (bits[target], bool(opened & bits[target]))
                if kind in alike:
                    continue
                alike.add(kind)
            result.append((f"nav({name})", (target, held, opened, positions)))
        if robot == layout.start:
            return result
        bit = bits[robot]
        here = layout.receptacles[robot]
        if not bit or opened & bit:
            if held == NOWHERE:
                seen: set[str] = set()
                for obj, place in enumerate(positions):
                    category = self.categories[obj]
                    if place == robot and category not in seen:
                        seen.add(category)
                        moved = positions[:obj] + (HELD,) + positions[obj + 1:]
                        result.append((f"pick({category})", (robot, obj, opened, moved)))
            else:
                moved = positions[:held] + (robot,) + positions[held + 1:]
                result.append((f"place({here})", (robot, NOWHERE, opened, moved)))
        if bit:
            skill = "close" if opened & bit else "open"
            result.append((f"{skill}({here})", (robot, held, opened ^ bit, positions)))
        return result

    # pyperplan's searches take any task offering these three members.
    @property
    def initial_state(self) -> State:
        return self.start

    def goal_reached(self, state: State) -> bool:
        return self.heuristic(state) == 0

    def get_successor_states(self, state: State) -> list[tuple[str, State]]:
        return self.successors(state)

    def search(self, max_steps: int) -> tuple[str, ...] | None:
        """A shortest skill sequence reaching some clause within max_steps, or None: pyperplan's A*.

        The bound is admissible and pyperplan's A* re-expands a state reached again on a shorter
        path, so the plan is optimal even where the bound is not consistent.
        """
        plan = astar_search(self, _WithinSteps(self, max_steps))
        return None if plan is None else tuple(plan)


class _WithinSteps:
    """The clause bound as a pyperplan heuristic; a node that cannot finish within the step limit is a dead end."""

    def __init__(self, task: SkillTask, max_steps: int) -> None:
        self.task = task
        self.max_steps = max_steps
        self.cache: dict[State, int] = {}

    def __call__(self, node: SearchNode) -> float:
        h = self.cache.get(node.state)
        if h is None:
            h = self.cache[node.state] = self.task.heuristic(node.state)
        return math.inf if node.g + h > self.max_steps else h
