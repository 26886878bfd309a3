"""The release's goal expressions turned into langbench goal trees (logic/).

A release goal is a nested dict: {"expr_type": AND | OR | NAND | NOR, "sub_exprs": [...],
"quantifier": EXISTS | FORALL (optional), "inputs": [{"name": "X", "expr_type": "pear"}]},
whose leaves are predicate strings such as "on_top(X, receptacle_aabb_sink_kitchen_counter)".
A quantifier binds its inputs over the connective of its sub-expressions; the N- forms negate
the result. Predicates map to ours: on_top becomes inside for a container (the fridge, the
drawers), not_holding() becomes hand_empty, opened_fridge / closed_fridge become opened / closed.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from typing import Any

from langbench.importers.llarp_names import ReleaseFormatError, receptacle, type_name
from langbench.logic import And, Atom, Exists, Expr, ForAll, Not, Or

_CALL = re.compile(r"^\s*([A-Za-z_]+)\((.*)\)\s*$")
_CONNECTIVES = {"AND": (And, False), "OR": (Or, False), "NAND": (And, True), "NOR": (Or, True)}
_STATE = {"opened_fridge": "opened", "closed_fridge": "closed", "opened_drawer": "opened", "closed_drawer": "closed"}


def parse_call(text: str) -> tuple[str, list[str]]:
    """'on_top(X, sink)' -> ('on_top', ['X', 'sink'])."""
    match = _CALL.match(text)
    if not match:
        raise ReleaseFormatError(f"not a predicate: {text!r}")
    arguments = [part.strip() for part in match.group(2).split(",")] if match.group(2).strip() else []
    return match.group(1), arguments


class GoalConverter:
    """Converts the goals of one episode: its object instances and containers are known."""

    def __init__(self, objects: Mapping[str, str], containers: frozenset[str], types: frozenset[str]) -> None:
        self.objects = objects  # release instance name -> langbench object id
        self.containers = containers
        self.types = types

    def _term(self, term: str, variables: Mapping[str, str]) -> str:
        if term in variables:
            return variables[term]
        if term in self.objects:
            return self.objects[term]
        name = receptacle(term)
        if name is None:
            raise ReleaseFormatError(f"goal names {term!r}, neither a variable, an object nor a receptacle")
        return name

    def _atom(self, text: str, variables: Mapping[str, str]) -> Atom:
        predicate, arguments = parse_call(text)
        terms = tuple(self._term(argument, variables) for argument in arguments)
        if predicate == "not_holding" and not terms:
            return Atom("hand_empty", ())
        if predicate in ("on_top", "in", "inside") and len(terms) == 2:
            return Atom("inside" if terms[1] in self.containers else "on_top", terms)
        if predicate in _STATE and len(terms) == 1:
            return Atom(_STATE[predicate], terms)
        if predicate in ("holding", "robot_at") and len(terms) == 1:
            return Atom(predicate, terms)
        raise ReleaseFormatError(f"goal predicate {text!r} has no langbench counterpart")

    def convert(self, node: Any, variables: Mapping[str, str] | None = None) -> Expr:
        variables = dict(variables or {})
        if isinstance(node, str):
            return self._atom(node, variables)
        if not isinstance(node, dict) or node.get("expr_type") not in _CONNECTIVES:
            raise ReleaseFormatError(f"goal node is neither a predicate nor AND/OR/NAND/NOR: {str(node)[:80]}")
        connective, negated = _CONNECTIVES[node["expr_type"]]
        quantifier = node.get("quantifier")
        bound: list[tuple[str, str]] = []
        for item in node.get("inputs") or []:
            category = type_name(str(item["expr_type"]))
            if category not in self.types:
                raise ReleaseFormatError(f"goal quantifies over {item['expr_type']!r}, not a catalogue type")
            variables[item["name"]] = f"?{str(item['name']).lower()}"
            bound.append((variables[item["name"]], category))
        if bound and quantifier not in ("EXISTS", "FORALL"):
            raise ReleaseFormatError(f"goal binds {[name for name, _ in bound]} without EXISTS or FORALL")
        body: Expr = connective(tuple(self.convert(child, variables) for child in node.get("sub_exprs") or []))
        quantify = Exists if quantifier == "EXISTS" else ForAll
        for variable, category in reversed(bound):
            body = quantify(variable, category, body)
        return Not(body) if negated else body
