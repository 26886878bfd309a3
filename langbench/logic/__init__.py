"""The one goal representation: predicate expressions that evaluate, print as PDDL and round-trip JSON."""

from langbench.logic.expr import And, Atom, Exists, Expr, ForAll, Not, Or, placeholders, substitute
from langbench.logic.evaluate import Fact, ground_quantifiers, evaluate
from langbench.logic.parse import parse_goal
from langbench.logic.serialize import from_json, to_json, to_pddl

__all__ = [
    "And", "Atom", "Exists", "Expr", "Fact", "ForAll", "Not", "Or", "evaluate", "from_json",
    "ground_quantifiers", "parse_goal", "placeholders", "substitute", "to_json", "to_pddl",
]
