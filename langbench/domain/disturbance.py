"""What an agent moved that the goal does not name: the objects the harder variant calls disturbed.

The goal names some objects (after its quantifiers are expanded over the scene, every object its
atoms mention); any other object the agent took off the receptacle it started on or in, and did not
put back, was disturbed. Moving everything in sight then fails the harder variant.
"""

from __future__ import annotations

from collections.abc import Set

from langbench.logic import Expr, Fact
from langbench.logic.expr import atoms

RESTING = ("on_top", "inside")  # the predicates that say where an object lies


def goal_objects(goal: Expr) -> frozenset[str]:
    """Every entity a grounded (quantifier-free) goal's atoms mention: the objects it names, and receptacles."""
    return frozenset(term for atom in atoms(goal) for term in atom.args)


def disturbed_objects(start: Set[Fact], now: Set[Fact], named: Set[str]) -> tuple[str, ...]:
    """The objects outside `named` no longer where they started (held, or on or in another receptacle), sorted."""
    return tuple(sorted(fact[1] for fact in start if fact[0] in RESTING and fact[1] not in named and fact not in now))
