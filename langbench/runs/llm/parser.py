"""Read a plan out of a model's free-form answer; never raises.

Accepted: the environment's skill names (`nav(black_table)`, `pick(apple)`, `place(sofa)`,
`open(fridge)`, `close(fridge)`, `STOP`), the paper's forms (`navigate("black table")`,
`place_on_recep("sofa")`, `open_fridge()`, `close_fridge()`, `open_cabinet("left drawer")`), names
written as in the instruction (spaces or underscores, quoted or not, with or without "the"), inside
code fences, a `plan = [...]` list, numbered or bulleted lists, with `#` or `//` comments. Skills are
read in order up to the first STOP. Calls that name no known skill are kept aside as `unknown`; an
answer with no skill at all is a format error for the caller to count.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

from langbench.domain import DOMAIN, STOP, Domain
from langbench.world import Catalogue
from langbench.world.catalogue import PICKABLE

_CALL = re.compile(r"\b([A-Za-z_][A-Za-z_0-9]*)\s*\(\s*([^()\n]*?)\s*\)|\bSTOP\b")
_COMMENT = re.compile(r"(#|//).*$", re.MULTILINE)
_KEYWORD = re.compile(r"^[a-z_]+\s*=\s*")
_ARTICLE = re.compile(r"^(the|a|an)_")


def verbs(domain: Domain = DOMAIN) -> dict[str, str]:
    """Every verb a model may write -> the skill it means: each skill's name, its taught verb and its other verbs, and stop."""
    found = {verb: skill.name for skill in domain.skills for verb in (skill.name, skill.taught_verb, *skill.verbs)}
    return {**found, "stop": STOP}


@dataclass(frozen=True)
class ParsedReply:
    """The skills read from one answer (action names, STOP last if present) and the calls not understood."""

    skills: tuple[str, ...]
    unknown: tuple[str, ...]

    @property
    def format_error(self) -> bool:
        return not self.skills


def normalize(name: str) -> str:
    """'"The Black-Table"' -> 'black_table': the key both ids and display names are looked up by."""
    name = _KEYWORD.sub("", name.strip().strip("'\"` ").lower())
    return _ARTICLE.sub("", re.sub(r"[\s\-]+", "_", name.strip("'\"` ")))


class SkillParser:
    """Maps answers to the action names of one action space, knowing every receptacle's and object's names."""

    def __init__(self, catalogue: Catalogue, action_names: Sequence[str], domain: Domain = DOMAIN) -> None:
        self.actions = frozenset(action_names)
        self.verbs = verbs(domain)
        self.by_category = {skill.name for skill in domain.skills if skill.kind(skill.named) == PICKABLE}  # pick(apple) names a category
        self.in_verb = tuple(f"{skill.name}_" for skill in domain.skills if skill.verb_names_argument)
        self.receptacles = {normalize(key): name for name, r in catalogue.receptacles.items() for key in (name, r.noun)}
        self.objects = {normalize(key): name for name, c in catalogue.categories.items() for key in (name, c.noun, c.plural_noun)}

    def parse(self, text: str) -> ParsedReply:
        skills: list[str] = []
        unknown: list[str] = []
        for match in _CALL.finditer(_COMMENT.sub("", text if isinstance(text, str) else "")):
            skill = STOP if match.group(1) is None else self._skill(match.group(1), match.group(2))
            if skill is None:
                unknown.append(match.group(0))
                continue
            skills.append(skill)
            if skill == STOP:
                break
        return ParsedReply(tuple(skills), tuple(unknown))

    def _skill(self, verb: str, argument: str) -> str | None:
        verb = verb.lower()
        kind = self.verbs.get(verb)
        if kind is None and verb.startswith(self.in_verb):
            kind, _, suffix = verb.partition("_")
            argument = argument or suffix  # open_fridge() names its receptacle; open_cabinet("x") its argument
        if kind is None:
            return None
        if kind == STOP:
            return STOP if not argument else None
        names = self.objects if kind in self.by_category else self.receptacles
        target = names.get(normalize(argument))
        skill = f"{kind}({target})"
        return skill if target is not None and skill in self.actions else None
