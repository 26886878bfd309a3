"""Build the episode's STRIPS task in memory for pyperplan, with the goal compiled to ground literals.

Concepts across layers: the operators are the skill table grounded (`domain.ground_skills`); a
goal tree (logic/) is grounded over the objects present and turned
into disjunctive normal form; each disjunct becomes a `reach-goal` operator whose
preconditions are the disjunct and whose add effect is the single task goal, so alternatives (exists, or) need no
special search. Negated facts are tracked by complement facts "(not-on_top a b)" that every
operator keeps in step. Clutter whose category no goal mentions is pruned (see relevant_objects).
This pyperplan task is the reference the fast skill search (planning/search.py) is tested against
and the model the PDDL files (langbench/pddl/) mirror.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from pyperplan.task import Operator, Task

from langbench.domain import DOMAIN, Domain, GroundSkill, SceneSymbols, ground_skills
from langbench.logic import And, Atom, Expr, Fact, Not, ground_quantifiers

GOAL_FACT = "(goal-reached)"
MAX_DISJUNCTS = 4096


class GoalTooLarge(ValueError):
    """The goal's normal form has more alternatives than a search can reasonably take."""


@dataclass(frozen=True, slots=True)
class Literal:
    fact: Fact
    positive: bool


def fact_name(fact: Fact) -> str:
    return "(" + " ".join(fact) + ")"


def complement_name(fact: Fact) -> str:
    return "(not-" + " ".join(fact) + ")"


def to_dnf(expr: Expr) -> list[frozenset[Literal]]:
    """Disjunctive normal form of a quantifier-free expression, kept minimal as it is built.

    Contradictory disjuncts are dropped and so is any disjunct that contains another (A or (A
    and B) is A, and reaching A is never dearer), so repeated or nested quantifiers over the
    same entities do not multiply the alternatives.
    """

    def dnf(node: Expr, positive: bool) -> list[frozenset[Literal]]:
        if isinstance(node, Atom):
            return [frozenset({Literal((node.predicate, *node.args), positive)})]
        if isinstance(node, Not):
            return dnf(node.child, not positive)
        conjunctive = isinstance(node, And) == positive
        parts = [dnf(child, positive) for child in node.children]  # type: ignore[union-attr]
        if not conjunctive:
            return _minimal([clause for part in parts for clause in part])
        result = [frozenset()]
        for part in parts:
            result = _minimal([a | b for a in result for b in part])
            if len(result) > MAX_DISJUNCTS:
                raise GoalTooLarge(f"more than {MAX_DISJUNCTS} alternatives")
        return result

    return dnf(expr, True)


def _minimal(clauses: list[frozenset[Literal]]) -> list[frozenset[Literal]]:
    """The consistent clauses that contain no other clause, in first-seen order."""
    unique = [c for c in dict.fromkeys(clauses) if not any(Literal(l.fact, not l.positive) in c for l in c)]
    if len(unique) < 2:
        return unique
    kept: list[frozenset[Literal]] = []
    for clause in sorted(unique, key=len):
        if not any(other <= clause for other in kept):
            kept.append(clause)
    minimal = set(kept)
    return [clause for clause in unique if clause in minimal]


def relevant_objects(grounded: Expr, symbols: SceneSymbols) -> list[str]:
    """Objects that can matter to a goal grounded over the scene: the rest is clutter no optimal plan touches.

    An object matters if the grounded goal names it, or if it shares a category with one that
    is named (pick(category) may take it instead). Any other object is never worth picking: no
    skill needs an object moved out of the way, the hand starts empty, and capacity is not
    symbolic. A goal on the hand itself (hand_empty) can be met by holding anything, so then
    every object matters.
    """
    found = list(_atoms(grounded))
    if any(atom.predicate == "hand_empty" for atom in found):
        return sorted(symbols.object_category)
    named = {arg for atom in found for arg in atom.args}
    categories = {category for obj, category in symbols.object_category.items() if obj in named}
    return sorted(obj for obj, category in symbols.object_category.items() if category in categories)


def _atoms(expr: Expr) -> Iterable[Atom]:
    if isinstance(expr, Atom):
        yield expr
    elif isinstance(expr, Not):
        yield from _atoms(expr.child)
    else:
        for child in expr.children:  # type: ignore[union-attr]
            yield from _atoms(child)


def build_task(
    goal: Expr,
    initial: frozenset[Fact],
    symbols: SceneSymbols,
    members: Mapping[str, tuple[str, ...]],
    prune: bool = True,
    domain: Domain = DOMAIN,
) -> tuple[Task, dict[str, GroundSkill]]:
    """The pyperplan Task for reaching `goal` from `initial` with the table's skills, and its operators by name."""
    grounded = ground_quantifiers(goal, members)
    objects = relevant_objects(grounded, symbols) if prune else sorted(symbols.object_category)
    actions = ground_skills(symbols, objects, domain)
    clauses = to_dnf(grounded)
    negated = {lit.fact for clause in clauses for lit in clause if not lit.positive}

    def names(facts: Iterable[Fact], complements: Iterable[Fact] = ()) -> frozenset[str]:
        return frozenset([fact_name(f) for f in facts] + [complement_name(f) for f in complements])

    operators = []
    for action in actions:
        operators.append(Operator(
            action.name,
            names(action.pre),
            names(action.add, negated & action.delete),
            names(action.delete, negated & action.add),
        ))
    for index, clause in enumerate(clauses):
        positives = [lit.fact for lit in clause if lit.positive]
        negatives = [lit.fact for lit in clause if not lit.positive]
        operators.append(Operator(f"reach-goal-{index}", names(positives, negatives), frozenset({GOAL_FACT}), frozenset()))

    initial_names = names(initial, (fact for fact in negated if fact not in initial))
    facts = set(initial_names) | {GOAL_FACT}
    for op in operators:
        facts |= op.preconditions | op.add_effects | op.del_effects
    task = Task("episode", facts, frozenset(initial_names), frozenset({GOAL_FACT}), operators)
    return task, {action.name: action for action in actions}
