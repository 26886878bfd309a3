"""Goal expression trees: atoms joined by and / or / not and typed exists / forall.

Terms are plain strings: `?x` is a variable, `{object}` a template placeholder (gone after
grounding), anything else an entity name. Nodes are frozen and hashable, so goals can be
compared, cached and used as dictionary keys.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Union

PLACEHOLDER = re.compile(r"^\{([a-z][a-z0-9_]*)\}$")


@dataclass(frozen=True, slots=True)
class Atom:
    predicate: str
    args: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class And:
    children: tuple["Expr", ...]


@dataclass(frozen=True, slots=True)
class Or:
    children: tuple["Expr", ...]


@dataclass(frozen=True, slots=True)
class Not:
    child: "Expr"


@dataclass(frozen=True, slots=True)
class Exists:
    var: str
    type: str
    body: "Expr"


@dataclass(frozen=True, slots=True)
class ForAll:
    var: str
    type: str
    body: "Expr"


Expr = Union[Atom, And, Or, Not, Exists, ForAll]


def map_terms(expr: Expr, rename: Callable[[str], str]) -> Expr:
    """The same tree with every term and quantifier type passed through `rename`."""
    if isinstance(expr, Atom):
        return Atom(expr.predicate, tuple(rename(arg) for arg in expr.args))
    if isinstance(expr, And):
        return And(tuple(map_terms(child, rename) for child in expr.children))
    if isinstance(expr, Or):
        return Or(tuple(map_terms(child, rename) for child in expr.children))
    if isinstance(expr, Not):
        return Not(map_terms(expr.child, rename))
    quantifier = type(expr)
    return quantifier(expr.var, rename(expr.type), map_terms(expr.body, rename))


def substitute(expr: Expr, binding: dict[str, str]) -> Expr:
    """Replace `{name}` placeholders (in terms and quantifier types) by the bound names."""

    def rename(term: str) -> str:
        match = PLACEHOLDER.match(term)
        return binding.get(match.group(1), term) if match else term

    return map_terms(expr, rename)


def placeholders(expr: Expr) -> set[str]:
    """The placeholder names an ungrounded goal still mentions."""
    found: set[str] = set()

    def collect(term: str) -> str:
        match = PLACEHOLDER.match(term)
        if match:
            found.add(match.group(1))
        return term

    map_terms(expr, collect)
    return found


def atoms(expr: Expr) -> list[Atom]:
    """Every atom of the tree, in order."""
    if isinstance(expr, Atom):
        return [expr]
    if isinstance(expr, (And, Or)):
        return [atom for child in expr.children for atom in atoms(child)]
    if isinstance(expr, Not):
        return atoms(expr.child)
    return atoms(expr.body)
