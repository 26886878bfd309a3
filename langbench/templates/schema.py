"""What a template file says: placeholders with their types, constraints, a goal and its phrasings.

A phrasing names placeholders as {name} (bare noun), {name:a} (with its indefinite article)
or {name:plural}; the goal is a PDDL formula over the same placeholders.
"""

from __future__ import annotations

import re
from functools import cached_property

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from langbench.logic import Expr, parse_goal, placeholders
from langbench.errors import GoalError

FIELD = re.compile(r"\{([a-z][a-z0-9_]*)(?::([a-z]+))?\}")
FORMS = ("a", "plural")


class Placeholder(BaseModel):
    """An entity slot: `type` is a catalogue type (pickable_object, fruit, surface, container, ...)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    type: str
    exclude: tuple[str, ...] = ()


class StartConstraint(BaseModel):
    """Where an object placeholder's instances must start: on or in the receptacle placeholder `at`."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    object: str
    at: str
    count: tuple[int, int] = (1, 1)


class Template(BaseModel):
    """One instruction template: a goal condition, its placeholder constraints and its phrasings."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    family: str = Field(pattern=r"^[a-z][a-z0-9_]*$")
    dataset: str = Field(pattern=r"^[a-z][a-z0-9_]*$")
    description: str = ""
    placeholders: dict[str, Placeholder]
    distinct: tuple[tuple[str, str], ...] = ()
    starts: tuple[StartConstraint, ...] = ()
    goal: str
    phrasings: tuple[str, ...] = Field(min_length=1)

    @field_validator("goal")
    @classmethod
    def _goal_parses(cls, text: str) -> str:
        try:
            parse_goal(text)
        except GoalError as exc:
            raise ValueError(f"goal does not parse: {exc}") from None
        return text

    @field_validator("phrasings")
    @classmethod
    def _phrasing_forms(cls, phrasings: tuple[str, ...]) -> tuple[str, ...]:
        for phrasing in phrasings:
            for match in FIELD.finditer(phrasing):
                if match.group(2) and match.group(2) not in FORMS:
                    raise ValueError(f"unknown form {{{match.group(1)}:{match.group(2)}}} in {phrasing!r}")
        return phrasings

    @model_validator(mode="after")
    def _names_are_declared(self) -> "Template":
        declared = set(self.placeholders)
        used = placeholders(self.goal_tree)
        for name in sorted(used - declared):
            raise ValueError(f"goal uses undeclared placeholder {{{name}}}")
        for pair in self.distinct:
            for name in pair:
                if name not in declared:
                    raise ValueError(f"distinct names undeclared placeholder {name!r}")
        for start in self.starts:
            for name in (start.object, start.at):
                if name not in declared:
                    raise ValueError(f"starts names undeclared placeholder {name!r}")
        for phrasing in self.phrasings:
            named = {match.group(1) for match in FIELD.finditer(phrasing)}
            if named - declared:
                raise ValueError(f"phrasing uses undeclared placeholder {sorted(named - declared)[0]!r}: {phrasing!r}")
            if used - named:
                raise ValueError(f"phrasing leaves out placeholder {sorted(used - named)[0]!r}: {phrasing!r}")
        return self

    @cached_property
    def goal_tree(self) -> Expr:
        return parse_goal(self.goal)
