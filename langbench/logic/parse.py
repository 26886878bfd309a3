"""Parse the PDDL goal syntax templates are written in, placeholders included: (on_top ?x {target})."""

from __future__ import annotations

import re

from langbench.errors import GoalError
from langbench.logic.expr import And, Atom, Exists, Expr, ForAll, Not, Or

_TOKEN = re.compile(r"\(|\)|[^\s()]+")
_NAME = re.compile(r"^(\?[A-Za-z][\w-]*|\{[a-z][a-z0-9_]*\}|[A-Za-z][\w-]*)$")

SExpr = str | list["SExpr"]


def _read(tokens: list[str], position: int) -> tuple[SExpr, int]:
    token = tokens[position]
    if token == ")":
        raise GoalError("unexpected ')'")
    if token != "(":
        return token, position + 1
    items: list[SExpr] = []
    position += 1
    while position < len(tokens) and tokens[position] != ")":
        item, position = _read(tokens, position)
        items.append(item)
    if position == len(tokens):
        raise GoalError("missing ')'")
    return items, position + 1


def _name(item: SExpr, what: str) -> str:
    if not isinstance(item, str) or not _NAME.match(item):
        raise GoalError(f"expected {what}, got {item!r}")
    return item


def _build(item: SExpr) -> Expr:
    if not isinstance(item, list) or not item:
        raise GoalError(f"expected a parenthesised formula, got {item!r}")
    head, *rest = item
    head = _name(head, "a connective or predicate")
    if head in ("and", "or"):
        children = tuple(_build(child) for child in rest)
        return And(children) if head == "and" else Or(children)
    if head == "not":
        if len(rest) != 1:
            raise GoalError("'not' takes exactly one formula")
        return Not(_build(rest[0]))
    if head in ("exists", "forall"):
        if len(rest) != 2 or not isinstance(rest[0], list) or len(rest[0]) != 3 or rest[0][1] != "-":
            raise GoalError(f"'{head}' is written ({head} (?x - type) formula)")
        var = _name(rest[0][0], "a variable")
        if not var.startswith("?"):
            raise GoalError(f"quantified variable must start with '?', got {var!r}")
        quantifier = Exists if head == "exists" else ForAll
        return quantifier(var, _name(rest[0][2], "a type"), _build(rest[1]))
    return Atom(head, tuple(_name(arg, "an argument") for arg in rest))


def parse_goal(text: str) -> Expr:
    """Parse one formula; raises GoalError with what went wrong."""
    tokens = _TOKEN.findall(text)
    if not tokens:
        raise GoalError("empty goal")
    try:
        tree, end = _read(tokens, 0)
    except IndexError:
        raise GoalError("missing ')'") from None
    if end != len(tokens):
        raise GoalError("text after the end of the formula")
    return _build(tree)
