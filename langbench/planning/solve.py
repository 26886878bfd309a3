"""Prove an episode solvable within the step limit and keep its optimal plan and subgoals."""

from __future__ import annotations

import enum
import logging
from collections.abc import Mapping
from dataclasses import dataclass

from pyperplan.heuristics.lm_cut import LmCutHeuristic
from pyperplan.search import astar_search

from langbench.domain import DOMAIN, Domain, SceneSymbols, apply_skill
from langbench.errors import RejectionReason
from langbench.logic import Expr, Fact, ground_quantifiers
from langbench.logic.evaluate import holds
from langbench.planning.search import SkillTask, searchable
from langbench.planning.task import GoalTooLarge, build_task, relevant_objects, to_dnf

MAX_STEPS = DOMAIN.budget

logging.getLogger("pyperplan").setLevel(logging.WARNING)


class Verdict(str, enum.Enum):
    """Why a planning attempt did or did not give a usable episode."""

    SOLVED = "solved"
    # each failed verdict is the rejection reason of the same name (the manifest's key)
    ALREADY_TRUE = RejectionReason.ALREADY_TRUE.value
    UNSOLVABLE = RejectionReason.UNSOLVABLE.value
    TOO_LONG = RejectionReason.TOO_LONG.value
    GOAL_TOO_LARGE = RejectionReason.GOAL_TOO_LARGE.value
    AMBIGUOUS_PLAN = RejectionReason.AMBIGUOUS_PLAN.value

    @property
    def rejection(self) -> RejectionReason:
        """What a candidate with this (failed) verdict is rejected for; a SOLVED verdict rejects nothing."""
        if self is Verdict.SOLVED:
            raise ValueError("a solved task is not a rejection")
        return RejectionReason(self.value)


@dataclass(frozen=True, slots=True)
class PlanResult:
    verdict: Verdict
    skills: tuple[str, ...] = ()
    subgoals: tuple[tuple[Fact, ...], ...] = ()


def replay(
    skills: tuple[str, ...], initial: frozenset[Fact], symbols: SceneSymbols, domain: Domain = DOMAIN,
) -> list[frozenset[Fact]] | None:
    """The states along a skill sequence (initial first), or None if some skill is invalid."""
    states = [initial]
    for skill in skills:
        after = apply_skill(states[-1], skill, symbols, domain)
        if after is None:
            return None
        states.append(after)
    return states


def solve(
    goal: Expr,
    initial: frozenset[Fact],
    symbols: SceneSymbols,
    members: Mapping[str, tuple[str, ...]],
    max_steps: int | None = None,
    prune: bool = True,
    domain: Domain = DOMAIN,
) -> PlanResult:
    """A* over the agent's skills with an admissible bound: the plan is optimal in the number of skills.

    The goal is grounded over the entities present and put in normal form (planning/task.py);
    a search that finds nothing within max_steps means TOO_LONG when some disjunct is
    consistent (every consistent disjunct is reachable in this domain), UNSOLVABLE otherwise.
    Subgoals are the facts each step of the plan makes true, replayed through the same skill
    semantics the environment executes. The compact search knows the standard skills only; a
    table that changes or adds one is searched as its STRIPS task (`solve_with_pyperplan`, unpruned).
    """
    if not searchable(domain):
        return solve_with_pyperplan(goal, initial, symbols, members, max_steps, prune=False, domain=domain)
    max_steps = domain.budget if max_steps is None else max_steps
    grounded = ground_quantifiers(goal, members)  # once: the start check, normal form, pruning and replay share it
    if holds(grounded, initial):
        return PlanResult(Verdict.ALREADY_TRUE)
    try:
        clauses = to_dnf(grounded)
    except GoalTooLarge:
        return PlanResult(Verdict.GOAL_TOO_LARGE)
    objects = relevant_objects(grounded, symbols) if prune else sorted(symbols.object_category)
    task = SkillTask.build(clauses, initial, symbols, objects)
    if not task.clauses:
        return PlanResult(Verdict.UNSOLVABLE)
    skills = task.search(max_steps)
    if skills is None:
        return PlanResult(Verdict.TOO_LONG)
    return _checked(skills, grounded, initial, symbols, domain)


def solve_with_pyperplan(
    goal: Expr,
    initial: frozenset[Fact],
    symbols: SceneSymbols,
    members: Mapping[str, tuple[str, ...]],
    max_steps: int | None = None,
    prune: bool = True,
    domain: Domain = DOMAIN,
) -> PlanResult:
    """The reference path: the table's instance-level STRIPS task searched by pyperplan's A* with LM-cut."""
    grounded = ground_quantifiers(goal, members)
    if holds(grounded, initial):
        return PlanResult(Verdict.ALREADY_TRUE)
    try:
        task, actions = build_task(goal, initial, symbols, members, prune=prune, domain=domain)
    except GoalTooLarge:
        return PlanResult(Verdict.GOAL_TOO_LARGE)
    operators = astar_search(task, LmCutHeuristic(task))
    if operators is None:
        return PlanResult(Verdict.UNSOLVABLE)
    skills = tuple(actions[op.name].skill for op in operators if op.name in actions)
    if len(skills) > (domain.budget if max_steps is None else max_steps):
        return PlanResult(Verdict.TOO_LONG)
    return _checked(skills, grounded, initial, symbols, domain)


def _checked(skills: tuple[str, ...], grounded: Expr, initial: frozenset[Fact], symbols: SceneSymbols,
             domain: Domain = DOMAIN) -> PlanResult:
    """The plan with its subgoals if it replays to a state where the grounded goal holds, else AMBIGUOUS_PLAN."""
    states = replay(skills, initial, symbols, domain)
    if states is None or not holds(grounded, states[-1]):
        return PlanResult(Verdict.AMBIGUOUS_PLAN)
    subgoals = tuple(tuple(sorted(after - before)) for before, after in zip(states, states[1:]))
    return PlanResult(Verdict.SOLVED, skills, subgoals)
