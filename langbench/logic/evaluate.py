"""Truth of a goal on a symbolic state: the single evaluator used by the planner, validator and env.

A state is a set of ground facts, each a tuple such as ("on_top", "apple_1", "sink").
Quantifiers range over `members`: each type name mapped to the entities of that type or below.
"""

from __future__ import annotations

from collections.abc import Mapping, Set

from langbench.logic.expr import And, Atom, Exists, Expr, Not, Or, map_terms

Fact = tuple[str, ...]


def ground_quantifiers(expr: Expr, members: Mapping[str, tuple[str, ...]]) -> Expr:
    """Expand exists into Or and forall into And over the entities present; the result has no variables."""
    if isinstance(expr, Atom):
        return expr
    if isinstance(expr, And):
        return And(tuple(ground_quantifiers(child, members) for child in expr.children))
    if isinstance(expr, Or):
        return Or(tuple(ground_quantifiers(child, members) for child in expr.children))
    if isinstance(expr, Not):
        return Not(ground_quantifiers(expr.child, members))
    instances = []
    for entity in members.get(expr.type, ()):
        bound = map_terms(expr.body, lambda term, var=expr.var, entity=entity: entity if term == var else term)
        instances.append(ground_quantifiers(bound, members))
    return Or(tuple(instances)) if isinstance(expr, Exists) else And(tuple(instances))


def holds(expr: Expr, facts: Set[Fact]) -> bool:
    """Truth of a quantifier-free expression: an empty And is true, an empty Or false."""
    if isinstance(expr, Atom):
        return (expr.predicate, *expr.args) in facts
    if isinstance(expr, And):
        return all(holds(child, facts) for child in expr.children)
    if isinstance(expr, Or):
        return any(holds(child, facts) for child in expr.children)
    if isinstance(expr, Not):
        return not holds(expr.child, facts)
    raise TypeError(f"holds() needs a quantifier-free expression, got {type(expr).__name__}")


def evaluate(expr: Expr, facts: Set[Fact], members: Mapping[str, tuple[str, ...]]) -> bool:
    """Truth of any goal on a state whose entities are listed by type in `members`."""
    return holds(ground_quantifiers(expr, members), facts)
