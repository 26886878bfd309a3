"""The skill table (domain/table.py) read three ways: the reference transition on fact states, the ground STRIPS operators, the action space.

Skills are named as the agent names them: nav(sink), pick(apple), place(sofa), open(fridge),
close(fridge). pick(category) takes the accessible instance with the smallest id, so a skill
sequence has exactly one outcome. `attempt_skill` is the one reference transition model; the
planner's operators (`ground_skills`, searched by planning/task.py) and the lifted PDDL actions
(`lifted_skills`, pddl/model.py) are the same table grounded. Fast paths that re-implement the
standard table for speed (env/state.py, planning/search.py with planning/clauses.py) say so in their
docstrings and are tested against `apply_skill` on random states and skills.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass

from langbench.domain.facts import START
from langbench.domain.fast import FAST
from langbench.domain.predicates import CONTAINER, LOCATION, SURFACE
from langbench.domain.scene import SceneSymbols
from langbench.domain.table import DOMAIN, KINDS, REACHES, RESTS, Domain, Failure, KindRules, Pattern, Skill
from langbench.logic import Fact
from langbench.world import Catalogue
from langbench.world.catalogue import PICKABLE, RECEPTACLE

STOP = "STOP"  # the agent's explicit end of an episode (required by the harder variant)

_SKILL = re.compile(r"^([a-z_]+)\(([a-z0-9_]+)\)$")
_SUPER = {SURFACE: RECEPTACLE, CONTAINER: RECEPTACLE, RECEPTACLE: LOCATION}  # kind -> the kind it is a case of


def parse_skill(skill: str, domain: Domain = DOMAIN) -> tuple[str, str]:
    match = _SKILL.match(skill)
    if not match or domain.skill(match.group(1)) is None:
        raise ValueError(f"not a skill: {skill!r}")
    return match.group(1), match.group(2)


def is_subkind(kind: str, of: str) -> bool:
    """Whether every entity of `kind` is one of `of` (a container is a receptacle is a location)."""
    while kind != of and kind in _SUPER:
        kind = _SUPER[kind]
    return kind == of


def receptacle_kind(entity: str, symbols: SceneSymbols) -> str | None:
    if entity in symbols.containers:
        return CONTAINER
    return SURFACE if entity in symbols.receptacles else None


def is_kind(entity: str, kind: str, symbols: SceneSymbols) -> bool:
    if kind == PICKABLE:
        return entity in symbols.object_category
    if entity == START:
        return kind == LOCATION
    found = receptacle_kind(entity, symbols)
    return found is not None and is_subkind(found, kind)


def entities(kind: str, symbols: SceneSymbols, objects: Iterable[str] | None = None) -> list[str]:
    """The scene's entities of `kind` in a fixed order: objects by id (of `objects` if given), START first among locations."""
    if kind == PICKABLE:
        return sorted(symbols.object_category if objects is None else objects)
    return [e for e in (START, *symbols.receptacles) if is_kind(e, kind, symbols)]


def _rules(receptacle: str, symbols: SceneSymbols, domain: Domain) -> KindRules | None:
    kind = receptacle_kind(receptacle, symbols)
    return None if kind is None else domain.kinds[kind]


def accessible_objects(facts: frozenset[Fact], receptacle: str, symbols: SceneSymbols, domain: Domain = DOMAIN) -> list[str]:
    """Objects an agent at `receptacle` can pick: resting on or in it, when its kind lets the hand reach them."""
    rules = _rules(receptacle, symbols, domain)
    if rules is None or any((need, receptacle) not in facts for need in rules.reach):
        return []
    return sorted(f[1] for f in facts if f[0] == rules.rests and f[2] == receptacle)


def _holds(fact: Pattern, binding: Mapping[str, str], facts: frozenset[Fact], symbols: SceneSymbols, domain: Domain) -> bool:
    predicate, values = fact[0], [binding[name] for name in fact[1:]]
    if predicate in KINDS:
        return is_kind(values[0], predicate, symbols)
    if predicate == RESTS:
        rules = _rules(values[1], symbols, domain)
        return rules is not None and (rules.rests, *values) in facts
    if predicate == REACHES:
        rules = _rules(values[0], symbols, domain)
        return rules is not None and all((need, values[0]) in facts for need in rules.reach)
    return (predicate, *values) in facts


def _spell(predicate: str, values: Sequence[str], rules_of: Callable[[str], KindRules]) -> list[Fact]:
    """The facts `predicate(values)` stands for: rests and reaches in the words of their receptacle's kind (`rules_of`)."""
    if predicate == RESTS:
        return [(rules_of(values[1]).rests, *values)]
    if predicate == REACHES:
        return [(need, values[0]) for need in rules_of(values[0]).reach]
    return [(predicate, *values)]


def _expand(fact: Pattern, binding: Mapping[str, str], symbols: SceneSymbols, domain: Domain) -> list[Fact]:
    """The ground facts a pattern stands for under `binding`: rests and reaches read the receptacle's kind."""
    return _spell(fact[0], [binding[name] for name in fact[1:]],
                  lambda receptacle: domain.kinds[receptacle_kind(receptacle, symbols)])  # type: ignore[index]


def attempt_skill(facts: frozenset[Fact], skill: str, symbols: SceneSymbols, domain: Domain = DOMAIN) -> frozenset[Fact] | Failure:
    """The state after `skill`, or the failure of its first unmet condition (then the skill is a no-op with a penalty)."""
    name, argument = parse_skill(skill, domain)
    entry = domain.by_name[name]
    by_category = entry.kind(entry.named) == PICKABLE
    scope = _Scope(entry, argument if by_category else None, facts, symbols, domain)
    bindings: list[dict[str, str]] = [{} if by_category else {entry.named: argument}]
    for condition in entry.pre:
        bindings = [found for partial in bindings for found in scope.bind(condition.fact, partial)]
        if not bindings:
            if condition.failure is None:
                raise ValueError(f"{skill}: the state has no fact for {condition.fact} (every state has one)")
            return condition.failure
    chosen = bindings[0]  # every parameter is named or bound by a condition (tests/domain/test_table.py)
    deleted = {f for pattern in entry.delete for f in _expand(pattern, chosen, symbols, domain)}
    added = {f for pattern in entry.add for f in _expand(pattern, chosen, symbols, domain)}
    return (facts - deleted) | added


@dataclass(frozen=True, slots=True)
class _Scope:
    """One attempt of a skill: binds its free parameters to the entities that make a condition true, in a fixed order."""

    skill: Skill
    category: str | None  # the category the agent named, when the named parameter is an object
    facts: frozenset[Fact]
    symbols: SceneSymbols
    domain: Domain

    def allowed(self, parameter: str, value: str) -> bool:
        if parameter == self.skill.named and self.category is not None:
            return self.symbols.object_category.get(value) == self.category
        return is_kind(value, self.skill.kind(parameter), self.symbols)

    def order(self, parameter: str, value: str) -> tuple[int, str]:
        """Objects by id, locations as the scene lists them (START first): the order ties are broken in."""
        if self.skill.kind(parameter) == PICKABLE:
            return 0, value
        return (0 if value == START else 1 + self.symbols.receptacles.index(value)), ""

    def bind(self, fact: Pattern, binding: dict[str, str]) -> list[dict[str, str]]:
        """Every extension of `binding` to the pattern's free parameters that makes it true."""
        free = [name for name in dict.fromkeys(fact[1:]) if name not in binding]

        def holds(trial: dict[str, str]) -> bool:
            return _holds(fact, trial, self.facts, self.symbols, self.domain)

        if not free:
            return [binding] if holds(binding) else []
        if fact[0] in KINDS or fact[0] == REACHES:
            pools = [[e for e in entities(self.skill.kind(name), self.symbols) if self.allowed(name, e)] for name in free]
            trials = [{**binding, **dict(zip(free, values))} for values in itertools.product(*pools)]
            return [trial for trial in trials if holds(trial)]
        stored = {rules.rests for rules in self.domain.kinds.values()} if fact[0] == RESTS else {fact[0]}
        found = []
        for candidate in self.facts:  # a stored fact of the predicate gives the free parameters their values
            if candidate[0] in stored and len(candidate) == len(fact):
                trial = dict(binding)
                if all(trial.setdefault(name, value) == value for name, value in zip(fact[1:], candidate[1:])) \
                        and all(self.allowed(name, trial[name]) for name in free) and holds(trial):
                    found.append(trial)
        return sorted(found, key=lambda trial: [self.order(name, trial[name]) for name in free])


def apply_skill(facts: frozenset[Fact], skill: str, symbols: SceneSymbols, domain: Domain = DOMAIN) -> frozenset[Fact] | None:
    """The state after `skill`, or None when the skill is invalid here (a no-op with a penalty).

    The benchmark's own skills run through their hand-written fast path (domain/fast.py), any other through `attempt_skill`.
    """
    name, argument = parse_skill(skill, domain)
    if name in FAST and name in domain.standard_skills:
        return FAST[name](facts, argument, symbols)
    outcome = attempt_skill(facts, skill, symbols, domain)
    return None if isinstance(outcome, Failure) else outcome


def action_space_names(catalogue: Catalogue, domain: Domain = DOMAIN) -> list[str]:
    """Every skill over every catalogue entity of its named parameter's kind, in table order, then STOP.

    Order: nav(r) for every receptacle, pick(c) for every category (held-out ones too, so Novel
    Objects needs no new actions), place(r) for every receptacle, open(r) and close(r) for every
    container, then STOP. Written into each manifest so that agents can map action indices to skills.
    """
    def named(kind: str) -> list[str]:
        if kind == PICKABLE:
            return list(catalogue.categories)
        return [name for name, r in catalogue.receptacles.items() if is_subkind(r.kind.value, kind)]

    return [*(f"{skill.name}({value})" for skill in domain.skills for value in named(skill.kind(skill.named))), STOP]


@dataclass(frozen=True, slots=True)
class GroundSkill:
    """An instance-level STRIPS operator; `skill` is the agent's name for it, e.g. pick(apple) for pick(apple_1,sink)."""

    name: str
    skill: str
    pre: frozenset[Fact]
    add: frozenset[Fact]
    delete: frozenset[Fact]


def ground_skills(symbols: SceneSymbols, objects: Iterable[str], domain: Domain = DOMAIN) -> list[GroundSkill]:
    """Every operator of the table over the given objects and the scene's locations, in table order.

    Kind conditions are decided here and leave no precondition; an operator that changes nothing
    (nav from a receptacle to itself) is left out, no optimal plan contains it.
    """
    objects = sorted(objects)
    result = []
    for skill in domain.skills:
        names = [name for name, _ in skill.parameters]
        for values in itertools.product(*(entities(kind, symbols, objects) for _, kind in skill.parameters)):
            binding = dict(zip(names, values))
            if not all(_static_holds(c.fact, binding, symbols) for c in skill.pre):
                continue
            pre = frozenset(f for c in skill.pre if c.fact[0] not in KINDS for f in _expand(c.fact, binding, symbols, domain))
            add = frozenset(f for p in skill.add for f in _expand(p, binding, symbols, domain))
            delete = frozenset(f for p in skill.delete for f in _expand(p, binding, symbols, domain))
            if add == delete:
                continue
            result.append(GroundSkill(f"{skill.name}({','.join(values)})", spoken_skill(skill, binding, symbols.object_category),
                                      pre, add, delete))
    return result


def spoken_skill(skill: Skill, binding: Mapping[str, str], object_category: Mapping[str, str]) -> str:
    """The agent's name for one grounding: pick(apple) for pick(apple_1, sink), nav(sofa) for nav(start, sofa)."""
    named = binding[skill.named]
    return f"{skill.name}({object_category[named] if skill.kind(skill.named) == PICKABLE else named})"


def _static_holds(fact: Pattern, binding: Mapping[str, str], symbols: SceneSymbols) -> bool:
    """Kind conditions, and the receptacles rests / reaches need: what a grounding can decide without a state."""
    values = [binding[name] for name in fact[1:]]
    if fact[0] in KINDS:
        return is_kind(values[0], fact[0], symbols)
    if fact[0] == RESTS:
        return receptacle_kind(values[1], symbols) is not None
    if fact[0] == REACHES:
        return receptacle_kind(values[0], symbols) is not None
    return True


@dataclass(frozen=True, slots=True)
class LiftedSkill:
    """One lifted PDDL action of a skill: its parameters typed, rests / reaches spelled out for one receptacle kind each."""

    name: str  # the skill's name plus the suffix of each receptacle kind it was spelled out for: pick_inside
    skill: Skill
    parameters: tuple[tuple[str, str], ...]
    pre: tuple[Fact, ...]  # patterns over parameter names
    add: tuple[Fact, ...]
    delete: tuple[Fact, ...]


def lifted_skills(domain: Domain = DOMAIN) -> list[LiftedSkill]:
    """The table as typed lifted actions: one per skill and kind of each receptacle that rests / reaches read.

    A kind condition becomes the parameter's type, so it must not be narrower than the kind declared.
    """
    result = []
    for skill in domain.skills:
        patterns = [c.fact for c in skill.pre] + list(skill.add) + list(skill.delete)
        split = list(dict.fromkeys(p[-1] for p in patterns if p[0] in (RESTS, REACHES)))
        for kinds in itertools.product(*(tuple(domain.kinds) for _ in split)):
            typed = dict(skill.parameters) | dict(zip(split, kinds))
            for condition in skill.pre:
                if condition.fact[0] in KINDS and not is_subkind(typed[condition.fact[1]], condition.fact[0]):
                    raise ValueError(f"{skill.name}: condition {condition.fact} is narrower than the parameter's kind")

            def spelled(pattern: Pattern) -> list[Fact]:
                return _spell(pattern[0], pattern[1:], lambda parameter: domain.kinds[typed[parameter]])

            result.append(LiftedSkill(
                skill.name + "".join(domain.kinds[kind].suffix for kind in kinds), skill, tuple(typed.items()),
                tuple(f for c in skill.pre if c.fact[0] not in KINDS for f in spelled(c.fact)),
                tuple(f for p in skill.add for f in spelled(p)), tuple(f for p in skill.delete for f in spelled(p)),
            ))
    return result
