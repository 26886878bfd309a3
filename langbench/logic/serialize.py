"""Goal trees to and from JSON (the episode format) and to PDDL goal text."""

from __future__ import annotations

from typing import Any

from langbench.errors import GoalError
from langbench.logic.expr import And, Atom, Exists, Expr, ForAll, Not, Or


def to_json(expr: Expr) -> dict[str, Any]:
    """A JSON-ready dict: {"atom": [pred, *args]}, {"and": [...]}, {"exists": {"var", "type", "body"}}."""
    if isinstance(expr, Atom):
        return {"atom": [expr.predicate, *expr.args]}
    if isinstance(expr, And):
        return {"and": [to_json(child) for child in expr.children]}
    if isinstance(expr, Or):
        return {"or": [to_json(child) for child in expr.children]}
    if isinstance(expr, Not):
        return {"not": to_json(expr.child)}
    key = "exists" if isinstance(expr, Exists) else "forall"
    return {key: {"var": expr.var, "type": expr.type, "body": to_json(expr.body)}}


def from_json(data: Any) -> Expr:
    """The inverse of to_json; raises GoalError naming the offending node."""
    if not isinstance(data, dict) or len(data) != 1:
        raise GoalError(f"a goal node is an object with one key, got {data!r:.60}")
    (key, value), = data.items()
    try:
        if key == "atom":
            predicate, *args = value
            return Atom(str(predicate), tuple(str(arg) for arg in args))
        if key in ("and", "or"):
            children = tuple(from_json(child) for child in value)
            return And(children) if key == "and" else Or(children)
        if key == "not":
            return Not(from_json(value))
        if key in ("exists", "forall"):
            quantifier = Exists if key == "exists" else ForAll
            return quantifier(str(value["var"]), str(value["type"]), from_json(value["body"]))
    except (TypeError, ValueError, KeyError) as exc:
        raise GoalError(f"malformed {key!r} node: {exc}") from None
    raise GoalError(f"unknown goal node {key!r}")


def to_pddl(expr: Expr) -> str:
    """The expression as a PDDL goal formula, e.g. (exists (?x - apple) (on_top ?x sink))."""
    if isinstance(expr, Atom):
        return "(" + " ".join((expr.predicate, *expr.args)) + ")"
    if isinstance(expr, (And, Or)):
        word = "and" if isinstance(expr, And) else "or"
        return f"({word}" + "".join(" " + to_pddl(child) for child in expr.children) + ")"
    if isinstance(expr, Not):
        return f"(not {to_pddl(expr.child)})"
    word = "exists" if isinstance(expr, Exists) else "forall"
    return f"({word} ({expr.var} - {expr.type}) {to_pddl(expr.body)})"
