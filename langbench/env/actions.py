"""The fixed action space: every skill of the table over the catalogue, the same in every episode.

Order: the skills in table order (domain/table.py), each over every catalogue entity its named
parameter can be: nav(r) for every receptacle, pick(c) for every category (held-out ones too, so
Novel Objects needs no new actions), place(r) for every receptacle, open(r) and close(r) for every
container, then STOP. STOP is always present so both variants share one space: it ends the episode
in both; in the standard variant success already ends the episode, so there STOP only gives up.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from langbench.domain import DOMAIN, STOP, Domain, action_space_names, parse_skill
from langbench.world import Catalogue

__all__ = ["STOP", "Action", "SkillKind", "action_space_names", "build_actions", "parse_action"]


class SkillKind(enum.Enum):
    """The standard table's skills, for code that treats each one apart (the learned policy's action masks)."""

    NAV = "nav"
    PICK = "pick"
    PLACE = "place"
    OPEN = "open"
    CLOSE = "close"
    STOP = "stop"


_KINDS = {kind.value: kind for kind in SkillKind}


@dataclass(frozen=True, slots=True)
class Action:
    """One entry of the action space: its index, its skill string and the parsed skill."""

    index: int
    name: str
    kind: SkillKind | None  # None for a skill only a copy of the table has
    argument: str
    verb: str  # the skill's name in the table, "stop" for STOP


def parse_action(index: int, name: str, domain: Domain = DOMAIN) -> Action:
    """An action from its skill string (STOP or a skill of the table)."""
    if name == STOP:
        return Action(index, name, SkillKind.STOP, "", SkillKind.STOP.value)
    verb, argument = parse_skill(name, domain)
    return Action(index, name, _KINDS.get(verb), argument, verb)


def build_actions(catalogue: Catalogue, domain: Domain = DOMAIN) -> tuple[Action, ...]:
    return tuple(parse_action(i, name, domain) for i, name in enumerate(action_space_names(catalogue, domain)))
