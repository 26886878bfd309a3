"""The skills as data, each written once: its parameters, what it needs (with the failure each need gives), what it adds and deletes, the line that teaches it.

Every model of what a skill does is derived from this table: the reference semantics and the
ground STRIPS operators (domain/skills.py), the planner's task (planning/task.py), the
unified-planning domain and domain.pddl (pddl/model.py), the env's action list (env/actions.py),
the prompt's skill lines and the parser's verbs (runs/llm). The fast paths (env/state.py,
planning/search.py) re-implement the standard table for speed and are tested against it.

A condition or effect is a predicate over the skill's parameters. A kind used as a predicate
(`receptacle`, `container`, ...) tests what an entity is and never changes. Two predicates follow
the receptacle's kind (`KindRules`, Minigrid's habit of putting an object's rules on the object):
`rests(o, r)` is on_top on a surface and inside a container, `reaches(r)` needs nothing at a
surface and opened at a container. Conditions are checked in order and the first false one is the
failure the feedback line gives; a condition binds the parameters it names that are not bound yet,
to the first entities (in id order) that make it true, so pick(apple) takes the smallest apple id.
"""

from __future__ import annotations

import enum
import functools
from collections.abc import Mapping
from dataclasses import dataclass, field

from langbench.domain.predicates import CONTAINER, LOCATION, PREDICATES, SURFACE
from langbench.world.catalogue import PICKABLE, RECEPTACLE

RESTS = "rests"
REACHES = "reaches"
KINDS = (PICKABLE, LOCATION, RECEPTACLE, SURFACE, CONTAINER)  # the kinds a parameter can have

Pattern = tuple[str, ...]  # a predicate, then parameter names: ("holding", "o")


class Failure(enum.Enum):
    """Why a skill was invalid: the value a trajectory records, and the reason the feedback line gives."""

    text: str

    def __new__(cls, value: str, text: str) -> Failure:
        member = object.__new__(cls)
        member._value_ = value
        member.text = text  # placeholders: {name} the argument as written, {noun} its category, {target} the receptacle it names, {here} where the robot stands
        return member

    NOT_IN_SCENE = ("not_in_scene", "there is no {name} in this house")
    AT_START = ("at_start", "walk to a receptacle first")
    HAND_FULL = ("hand_full", "your hand is full")
    NOT_HERE = ("not_here", "no {noun} here")
    CLOSED = ("closed", "{here} is closed")
    HAND_EMPTY = ("hand_empty", "you hold nothing")
    NOT_THERE = ("not_there", "you are not at {target}")
    DOES_NOT_OPEN = ("does_not_open", "{target} does not open")
    ALREADY_OPEN = ("already_open", "{target} is already open")
    ALREADY_CLOSED = ("already_closed", "{target} is already closed")


@dataclass(frozen=True, slots=True)
class Condition:
    """A fact a skill needs, and the failure when it is false (None: it only binds a parameter and always holds)."""

    fact: Pattern
    failure: Failure | None


@dataclass(frozen=True, slots=True)
class Skill:
    """One skill as the agent names it, e.g. pick(apple): a lifted STRIPS operator plus how agents write it.

    `named` is the parameter the agent's skill names; an object is named by its category. The
    action space holds one skill per entity of that parameter's kind in the catalogue.
    """

    name: str
    parameters: tuple[tuple[str, str], ...]  # (name, kind), in the order of the PDDL action
    named: str
    pre: tuple[Condition, ...]
    add: tuple[Pattern, ...]
    delete: tuple[Pattern, ...]
    teach: str  # the prompt's line, "verb(what): what it does"; its verb is read as this skill too
    verbs: tuple[str, ...] = ()  # other verbs the parser reads as this skill
    verb_names_argument: bool = False  # the paper's open_fridge(): the argument may be written into the verb

    def kind(self, parameter: str) -> str:
        return dict(self.parameters)[parameter]

    @property
    def taught_verb(self) -> str:
        return self.teach.split("(", 1)[0]


@dataclass(frozen=True, slots=True)
class KindRules:
    """What a receptacle kind means to the skills: how objects rest on it and what reaching them needs."""

    rests: str  # the predicate of an object on or in it
    reach: tuple[str, ...]  # facts about it that must hold to pick from it or place into it
    suffix: str  # appended to the name of a lifted PDDL action that works on this kind


def _door_skill(verb: str, before: str, after: str, already: Failure) -> Skill:
    """open and close: at the container, its door from `before` to `after`."""
    return Skill(
        verb, (("c", CONTAINER),), "c",
        (Condition((RECEPTACLE, "c"), Failure.NOT_IN_SCENE), Condition(("robot_at", "c"), Failure.NOT_THERE),
         Condition((CONTAINER, "c"), Failure.DOES_NOT_OPEN), Condition((before, "c"), already)),
        ((after, "c"),), ((before, "c"),),
        f"{verb}(container): {verb} the container you stand at", verb_names_argument=True,
    )


SKILLS: tuple[Skill, ...] = (
    Skill(
        "nav", (("source", LOCATION), ("target", RECEPTACLE)), "target",
        (Condition((RECEPTACLE, "target"), Failure.NOT_IN_SCENE), Condition(("robot_at", "source"), None)),
        (("robot_at", "target"),), (("robot_at", "source"),),
        "navigate(receptacle): walk to a receptacle", ("navigate_to", "go_to", "goto", "move_to", "walk_to"),
    ),
    Skill(
        "pick", (("o", PICKABLE), ("r", RECEPTACLE)), "o",
        (Condition(("robot_at", "r"), Failure.AT_START), Condition(("hand_empty",), Failure.HAND_FULL),
         Condition((REACHES, "r"), Failure.CLOSED), Condition((RESTS, "o", "r"), Failure.NOT_HERE)),
        (("holding", "o"),), ((RESTS, "o", "r"), ("hand_empty",)),
        "pick(object): pick up an object at the receptacle you stand at", ("pick_up", "pickup", "grab"),
    ),
    Skill(
        "place", (("o", PICKABLE), ("r", RECEPTACLE)), "r",
        (Condition(("holding", "o"), Failure.HAND_EMPTY), Condition((RECEPTACLE, "r"), Failure.NOT_IN_SCENE),
         Condition(("robot_at", "r"), Failure.NOT_THERE), Condition((REACHES, "r"), Failure.CLOSED)),
        ((RESTS, "o", "r"), ("hand_empty",)), (("holding", "o"),),
        "place(receptacle): put down what you hold at the receptacle you stand at",
        ("place_on_recep", "place_on", "place_in", "put"),
    ),
    _door_skill("open", "closed", "opened", Failure.ALREADY_OPEN),
    _door_skill("close", "opened", "closed", Failure.ALREADY_CLOSED),
)
RECEPTACLE_KINDS: Mapping[str, KindRules] = {
    SURFACE: KindRules("on_top", (), ""),
    CONTAINER: KindRules("inside", ("opened",), "_inside"),
}
STANDARD = {skill.name: skill for skill in SKILLS}
BUDGET = 32  # skills an episode may take; the planner proves every goal reachable within it


@dataclass(frozen=True)
class Domain:
    """The skill table with the predicates and receptacle kinds it speaks of, and the episode budget.

    Pass a copy (dataclasses.replace) to the derived models to change a skill or add one.
    """

    skills: tuple[Skill, ...] = SKILLS
    predicates: Mapping[str, tuple[tuple[str, str], ...]] = field(default_factory=lambda: PREDICATES)
    kinds: Mapping[str, KindRules] = field(default_factory=lambda: RECEPTACLE_KINDS)
    budget: int = BUDGET

    @functools.cached_property
    def by_name(self) -> dict[str, Skill]:
        return {skill.name: skill for skill in self.skills}

    @functools.cached_property
    def standard_skills(self) -> frozenset[str]:
        """The skills whose rows are the benchmark's own (SKILLS), with its receptacle kinds: those a fast path may run.

        A fast path runs the skills of this set it implements; tests hold it to the rows, so a row
        edited in SKILLS fails them until the fast path follows, and a row added runs through the table.
        The fast paths know surfaces and containers only: with another receptacle kind, none applies.
        """
        if self.kinds != RECEPTACLE_KINDS:
            return frozenset()
        return frozenset(skill.name for skill in self.skills if STANDARD.get(skill.name) == skill)

    def skill(self, name: str) -> Skill | None:
        return self.by_name.get(name)


DOMAIN = Domain()
