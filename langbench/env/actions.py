"""The fixed action space: every skill parameterization over the catalogue, the same in every episode.

Order: nav(r) and place(r) for every receptacle, pick(c) for every category (held-out ones too, so
Novel Objects needs no new actions), open(r) and close(r) for every container, then STOP. STOP is
always present so both variants share one space: it ends the episode in both; in the standard
variant success already ends the episode, so there STOP only gives up.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from langbench.domain import STOP, action_space_names, parse_skill
from langbench.world import Catalogue

__all__ = ["STOP", "Action", "SkillKind", "action_space_names", "parse_action"]

class SkillKind(enum.Enum):
    NAV = "nav"
    PICK = "pick"
    PLACE = "place"
    OPEN = "open"
    CLOSE = "close"
    STOP = "stop"


@dataclass(frozen=True, slots=True)
class Action:
    """One entry of the action space: its index, its skill string and the parsed skill."""

    index: int
    name: str
    kind: SkillKind
    argument: str


def parse_action(index: int, name: str) -> Action:
    """An action from its skill string (STOP or a skill that `domain.skills` understands)."""
    if name == STOP:
        return Action(index, name, SkillKind.STOP, "")
    kind, argument = parse_skill(name)
    return Action(index, name, SkillKind(kind), argument)


def build_actions(catalogue: Catalogue) -> tuple[Action, ...]:
    return tuple(parse_action(i, name) for i, name in enumerate(action_space_names(catalogue)))
