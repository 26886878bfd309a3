"""What a template file says: placeholders with their types, constraints, a goal and its phrasings.

A phrasing names placeholders as {name} (bare noun), {name:a} (with its indefinite article)
or {name:plural}; the goal is a PDDL formula over the same placeholders.

Placeholders say how the sentence refers to their entity (`refer`):
- `name` (default): the catalogue noun ("apple", "TV stand");
- `appearance`: an object described by catalogue attributes ("round red fruit"), chosen so that
  it picks out the bound category in the scene (grounding keeps look-alikes out of the clutter);
- `position`: a receptacle named by a neighbour ("surface to the left of the sink"); grounding
  rejects the candidate when the house gives the receptacle no neighbour;
- `use`: an object implied by a situation it resolves ("tighten a loose screw").
A `hidden` placeholder (e.g. a source the agent must search for) is bound but named in no phrasing;
every other placeholder appears in every phrasing. A placeholder that the goal does not mention
(a distractor of Irrelevant Instruction Text) must have a `starts` entry so its sentence is true.
A `heldout` placeholder takes only held-out categories (Novel Objects), whatever the split offers.
`start_open` gives, per container (placeholder or receptacle name), the chance that it starts open:
1.0 for "close the fridge", 0.5 for the conditional instructions.
`type` names the task type (move_to, swap, go_to, ...): what the robot must do, whatever the words.
A split's mix (data/splits.yaml) gives each type a weight, shared equally by the families of that type.
`keep_as_found` lists containers of `start_open` whose start state the goal also requires at the
end: a conditional on the container's state ("if the fridge is open ...") must be obeyed, not
satisfied by opening or closing the container to switch branches.
"""

from __future__ import annotations

import enum
import re
from functools import cached_property

from typing import NoReturn

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator
from pydantic_core import PydanticCustomError

from langbench.logic import Expr, parse_goal, placeholders
from langbench.errors import GoalError

FIELD = re.compile(r"\{([a-z][a-z0-9_]*)(?::([a-z]+))?\}")
FORMS = ("a", "plural")
# The template dataset of the training families (a template's `dataset:`, not a split name): lint keeps
# its rules and its phrasings apart from every other dataset's.
TRAIN_DATASET = "train"


def fail(field: tuple[str | int, ...], message: str) -> NoReturn:
    """Reject a template naming the field at fault, so the loader can point at its line."""
    raise PydanticCustomError("template_field", "{message}", {"message": message, "field": list(field)})


class Refer(str, enum.Enum):
    """How a phrasing names the entity bound to a placeholder."""

    NAME = "name"
    APPEARANCE = "appearance"
    POSITION = "position"
    USE = "use"


# The forms ({name:form}) each way of referring can produce; None is the bare {name}.
REFER_FORMS: dict[Refer, tuple[str | None, ...]] = {
    Refer.NAME: (None, "a", "plural"),
    Refer.APPEARANCE: (None, "a", "plural"),
    Refer.POSITION: (None,),
    Refer.USE: (None,),
}


class Placeholder(BaseModel):
    """An entity slot: `type` is a catalogue type (pickable_object, fruit, surface, container, ...)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    type: str
    exclude: tuple[str, ...] = ()
    hidden: bool = False
    refer: Refer = Refer.NAME
    heldout: bool = False  # only held-out categories may fill it (Novel Objects)


class StartConstraint(BaseModel):
    """Where an object placeholder's instances must start: on or in the receptacle placeholder `at`."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    object: str
    at: str
    count: tuple[int, int] = (1, 1)

    @model_validator(mode="after")
    def _count_range(self) -> "StartConstraint":
        low, high = self.count
        if low < 0 or high < low:
            raise ValueError(f"count must be [low, high] with 0 <= low <= high, got {list(self.count)}")
        return self


class Template(BaseModel):
    """One instruction template: a goal condition, its placeholder constraints and its phrasings."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    family: str = Field(pattern=r"^[a-z][a-z0-9_]*$")
    dataset: str = Field(pattern=r"^[a-z][a-z0-9_]*$")
    type: str = Field(pattern=r"^[a-z][a-z0-9_]*$")  # task type: what the robot must do; a split's mix weighs types
    description: str = ""
    placeholders: dict[str, Placeholder]
    distinct: tuple[tuple[str, str], ...] = ()
    starts: tuple[StartConstraint, ...] = ()
    start_open: dict[str, float] = {}
    keep_as_found: tuple[str, ...] = ()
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
            leftover = FIELD.sub("", phrasing)
            if "{" in leftover or "}" in leftover:
                raise ValueError(f"stray brace in {phrasing!r}")
        return phrasings

    @field_validator("start_open")
    @classmethod
    def _chances(cls, chances: dict[str, float]) -> dict[str, float]:
        for name, chance in chances.items():
            if not 0.0 <= chance <= 1.0:
                raise ValueError(f"start_open.{name} must be a chance in [0, 1], got {chance}")
        return chances

    @model_validator(mode="after")
    def _kept_containers_have_a_start_state(self) -> "Template":
        for index, name in enumerate(self.keep_as_found):
            if name not in self.start_open:
                fail(("keep_as_found", index), f"keep_as_found names {name!r}, which start_open does not give a start state")
        return self

    @model_validator(mode="after")
    def _names_are_declared(self) -> "Template":
        declared = set(self.placeholders)
        used = placeholders(self.goal_tree)
        for name in sorted(used - declared):
            fail(("goal",), f"goal uses undeclared placeholder {{{name}}}")
        for position, pair in enumerate(self.distinct):
            for name in pair:
                if name not in declared:
                    fail(("distinct", position), f"distinct names undeclared placeholder {name!r}")
        for position, start in enumerate(self.starts):
            for key, name in (("object", start.object), ("at", start.at)):
                if name not in declared:
                    fail(("starts", position, key), f"starts names undeclared placeholder {name!r}")
        started = {name for start in self.starts for name in (start.object, start.at)}
        for name in sorted(declared - used - started):
            fail(("placeholders", name), f"placeholder {name!r} is in neither the goal nor starts, so nothing makes its text true")
        shown = {name for name, p in self.placeholders.items() if not p.hidden}
        for position, phrasing in enumerate(self.phrasings):
            where = ("phrasings", position)
            named = {match.group(1) for match in FIELD.finditer(phrasing)}
            if named - declared:
                fail(where, f"phrasing uses undeclared placeholder {sorted(named - declared)[0]!r}: {phrasing!r}")
            if named - shown:
                fail(where, f"phrasing names hidden placeholder {sorted(named - shown)[0]!r}: {phrasing!r}")
            if shown - named:
                fail(where, f"phrasing leaves out placeholder {sorted(shown - named)[0]!r}: {phrasing!r}")
            for match in FIELD.finditer(phrasing):
                refer = self.placeholders[match.group(1)].refer
                if match.group(2) not in REFER_FORMS[refer]:
                    fail(where, f"{{{match.group(1)}:{match.group(2)}}} has no such form when refer is {refer.value!r}")
        return self

    @cached_property
    def goal_tree(self) -> Expr:
        return parse_goal(self.goal)

    @property
    def shown(self) -> tuple[str, ...]:
        """The placeholders every phrasing names, in declaration order (they make the sentence differ)."""
        return tuple(name for name, p in self.placeholders.items() if not p.hidden)

    def slots(self, phrasing_index: int) -> list[tuple[str, str | None]]:
        """The (placeholder, form) slots of one phrasing, left to right."""
        return [(m.group(1), m.group(2)) for m in FIELD.finditer(self.phrasings[phrasing_index])]
