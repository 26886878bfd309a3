"""The facts of a symbolic state: ground atoms as tuples, and the few readings every layer makes of them.

A state is a frozenset of facts such as ("on_top", "apple_0", "table_1") or ("hand_empty",);
`domain/predicates.py` says which predicates exist and what their arguments name.
"""

from __future__ import annotations

from langbench.logic import Fact

START = "start"  # where the robot stands before its first nav; a location, not a receptacle
HAND_EMPTY: Fact = ("hand_empty",)


def robot_location(facts: frozenset[Fact]) -> str:
    for fact in facts:
        if fact[0] == "robot_at":
            return fact[1]
    raise ValueError("state has no robot_at fact")


def held_object(facts: frozenset[Fact]) -> str | None:
    for fact in facts:
        if fact[0] == "holding":
            return fact[1]
    return None


def fact_text(fact: Fact) -> str:
    return " ".join(fact)


def text_fact(text: str) -> Fact:
    return tuple(text.split())
