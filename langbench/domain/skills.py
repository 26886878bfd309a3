"""The skill semantics of BENCHMARK.md on symbolic states: the one reference transition model.

Skills are named as the agent names them: nav(sink), pick(apple), place(sofa), open(fridge),
close(fridge). pick(category) takes the accessible instance with the smallest id, so a skill
sequence has exactly one outcome. The planner searches instance-level STRIPS operators
(planning/task.py) and its plan is turned into these skills and replayed here. Fast paths that
re-implement this model for speed (env/state.py, planning/search.py with planning/clauses.py) say so
in their docstrings and are tested against `apply_skill` on random states and skills.
"""

from __future__ import annotations

import re

from langbench.domain.facts import HAND_EMPTY, START, held_object, robot_location
from langbench.domain.scene import SceneSymbols
from langbench.logic import Fact
from langbench.world import Catalogue

STOP = "STOP"  # the agent's explicit end of an episode (required by the harder variant)

_SKILL = re.compile(r"^(nav|pick|place|open|close)\(([a-z0-9_]+)\)$")


def parse_skill(skill: str) -> tuple[str, str]:
    match = _SKILL.match(skill)
    if not match:
        raise ValueError(f"not a skill: {skill!r}")
    return match.group(1), match.group(2)


def accessible_objects(facts: frozenset[Fact], receptacle: str, symbols: SceneSymbols) -> list[str]:
    """Objects an agent at `receptacle` can pick: on top of it, or inside it while it is open."""
    if receptacle in symbols.containers:
        if ("opened", receptacle) not in facts:
            return []
        return sorted(f[1] for f in facts if f[0] == "inside" and f[2] == receptacle)
    return sorted(f[1] for f in facts if f[0] == "on_top" and f[2] == receptacle)


def apply_skill(facts: frozenset[Fact], skill: str, symbols: SceneSymbols) -> frozenset[Fact] | None:
    """The state after `skill`, or None when the skill is invalid here (a no-op with a penalty)."""
    name, argument = parse_skill(skill)
    here = robot_location(facts)
    if name == "nav":
        if argument not in symbols.receptacles:
            return None
        return (facts - {("robot_at", here)}) | {("robot_at", argument)}
    if name == "pick":
        if HAND_EMPTY not in facts or here == START:
            return None
        for obj in accessible_objects(facts, here, symbols):
            if symbols.object_category[obj] == argument:
                rest = {("on_top", obj, here), ("inside", obj, here), HAND_EMPTY}
                return (facts - rest) | {("holding", obj)}
        return None
    if name == "place":
        held = held_object(facts)
        if held is None or argument != here:
            return None
        if here in symbols.containers:
            if ("opened", here) not in facts:
                return None
            put: Fact = ("inside", held, here)
        else:
            put = ("on_top", held, here)
        return (facts - {("holding", held)}) | {put, HAND_EMPTY}
    if argument != here or argument not in symbols.containers:
        return None
    before, after = (("closed", "opened") if name == "open" else ("opened", "closed"))
    if (before, argument) not in facts:
        return None
    return (facts - {(before, argument)}) | {(after, argument)}


def action_space_names(catalogue: Catalogue) -> list[str]:
    """Every skill parameterization over the catalogue, then STOP: the fixed action space of every episode.

    Order: nav(r) for every receptacle, pick(c) for every category (held-out ones too, so Novel
    Objects needs no new actions), place(r), open(r) and close(r) for every container, then STOP.
    Written into each manifest so that agents can map action indices to skills.
    """
    receptacles = list(catalogue.receptacles)
    containers = [name for name, r in catalogue.receptacles.items() if r.opens]
    return [
        *(f"nav({r})" for r in receptacles),
        *(f"pick({c})" for c in catalogue.categories),
        *(f"place({r})" for r in receptacles),
        *(f"open({r})" for r in containers),
        *(f"close({r})" for r in containers),
        STOP,
    ]
