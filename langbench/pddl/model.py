"""The household domain as a unified-planning model: types from the catalogue, the skill table's skills as actions.

Its fluents are the domain's predicate table (`langbench.domain.predicates`), with the same argument kinds.

Concepts across layers: a catalogue category is a PDDL type under its group under
pickable_object; a receptacle is a surface or a container under receptacle, itself under
location (the robot's start pose is the one location that is no receptacle). The actions are
the skill table's lifted skills (`domain.lifted_skills`), the same table `planning/task.py` grounds:
nav, pick / place on surfaces, pick_inside / place_inside on open containers, open, close. nav(r, r)
is allowed in the lifted form; it changes nothing, so no optimal plan contains it.

A goal that is not a conjunction of facts is compiled the way planning/task.py does it: each
disjunct of its normal form is a zero-argument reach_goal action adding `goal_reached`, and a
negated fact is read through a complement fluent (`not_on_top`, ...) that every action keeps in
step (for robot_at, the other locations are spelled out instead, see _located). Those additions make a per-problem domain; a plain goal uses the shared one.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

from unified_planning.environment import Environment
from unified_planning.model import Fluent, FNode, InstantaneousAction, Object, Parameter, Problem
from unified_planning.model.types import Type

from langbench.domain import DOMAIN, LOCATION, START, Domain, lifted_skills
from langbench.domain.skills import spoken_skill
from langbench.logic import Fact
from langbench.planning.task import Literal
from langbench.world import Catalogue
from langbench.world.catalogue import PICKABLE, RECEPTACLE, ReceptacleKind

GOAL_REACHED = "goal_reached"
REACH_GOAL = "reach_goal_"
COMPLEMENT = "not_"

class ClosedWorldProblem(Problem):
    """A problem whose fluents all default to false and whose start facts are all set true.

    Its initial values are then exactly the explicit ones. unified-planning's own `initial_values`
    grounds every fluent over every object (about 50 ms an episode) only to add false values,
    which a PDDL :init leaves out anyway.
    """

    @property
    def initial_values(self) -> dict[FNode, FNode]:
        return self.explicit_initial_values


@dataclass
class DomainModel:
    """The lifted domain in its own unified-planning environment, built once from the catalogue and the skill table."""

    catalogue: Catalogue
    env: Environment = field(default_factory=Environment)
    domain: Domain = DOMAIN
    types: dict[str, Type] = field(init=False)
    fluents: dict[str, Fluent] = field(init=False)

    def __post_init__(self) -> None:
        manager = self.env.type_manager
        location = manager.UserType(LOCATION)
        receptacle = manager.UserType(RECEPTACLE, location)
        pickable = manager.UserType(PICKABLE)
        types = {LOCATION: location, RECEPTACLE: receptacle, PICKABLE: pickable}
        for kind in ReceptacleKind:
            types[kind.value] = manager.UserType(kind.value, receptacle)
        for group in self.catalogue.groups:
            types[group] = manager.UserType(group, pickable)
        for category in self.catalogue.categories.values():
            types[category.name] = manager.UserType(category.name, types[category.group])
        self.types = types
        self.fluents = {
            name: Fluent(name, None, self._params(signature, types), self.env)
            for name, signature in self.domain.predicates.items()
        }

    def _params(self, signature: tuple[tuple[str, str], ...], types: Mapping[str, Type]) -> list[Parameter]:
        return [Parameter(name, types[t], self.env) for name, t in signature]

    def complement(self, predicate: str) -> Fluent:
        signature = self.domain.predicates[predicate]
        return Fluent(COMPLEMENT + predicate, None, self._params(signature, self.types), self.env)

    def actions(self, complemented: frozenset[str] = frozenset()) -> list[InstantaneousAction]:
        """The lifted skills; facts of a `complemented` predicate also flip their complement fluent."""
        f, t = self.fluents, self.types
        complements = {name: self.complement(name) for name in complemented}

        def effect(action: InstantaneousAction, predicate: str, args: tuple, value: bool) -> None:
            action.add_effect(f[predicate](*args), value)
            if predicate in complements:
                action.add_effect(complements[predicate](*args), not value)

        result = []
        for lifted in lifted_skills(self.domain):
            action = InstantaneousAction(lifted.name, _env=self.env, **{name: t[kind] for name, kind in lifted.parameters})
            parameters = {name: parameter for (name, _), parameter in zip(lifted.parameters, action.parameters)}
            for fact in lifted.pre:
                action.add_precondition(f[fact[0]](*(parameters[name] for name in fact[1:])))
            for facts, value in ((lifted.delete, False), (lifted.add, True)):
                for fact in facts:
                    effect(action, fact[0], tuple(parameters[name] for name in fact[1:]), value)
            result.append(action)
        return result

    def problem(
        self,
        name: str,
        object_category: Mapping[str, str],
        receptacle_kind: Mapping[str, str],
        initial: frozenset[Fact],
        clauses: list[frozenset[Literal]],
    ) -> Problem:
        """One episode's problem: its objects, start facts, and the goal clauses (compiled unless plain)."""
        problem = ClosedWorldProblem(name, self.env)
        for type_ in self.types.values():
            problem._add_user_type(type_)  # the shared domain declares the whole hierarchy, used or not
        objects = {START: Object(START, self.types[LOCATION], self.env)}
        for receptacle, kind in receptacle_kind.items():
            objects[receptacle] = Object(receptacle, self.types[kind], self.env)
        for obj, category in object_category.items():
            objects[obj] = Object(obj, self.types[category], self.env)
        problem.add_objects(objects.values())
        clauses = [kept for clause in clauses if (kept := _decided(clause, initial, objects, self.types, self.domain)) is not None]
        clauses = _located(clauses, (START, *receptacle_kind))
        plain = len(clauses) == 1 and all(literal.positive for literal in clauses[0])
        negated = {lit.fact for clause in clauses for lit in clause if not lit.positive}
        complemented = frozenset(fact[0] for fact in negated)
        for fluent in self.fluents.values():
            problem.add_fluent(fluent, default_initial_value=False)
        complements = {predicate: self.complement(predicate) for predicate in sorted(complemented)}
        for fluent in complements.values():
            problem.add_fluent(fluent, default_initial_value=False)
        problem.add_actions(self.actions(complemented))
        for fact in sorted(initial):
            problem.set_initial_value(self._fact(fact, objects), True)
        for fact in sorted(negated - initial):
            problem.set_initial_value(complements[fact[0]](*(objects[a] for a in fact[1:])), True)
        if plain:
            for literal in sorted(clauses[0], key=lambda lit: lit.fact):
                problem.add_goal(self._fact(literal.fact, objects))
            return problem
        reached = Fluent(GOAL_REACHED, None, [], self.env)
        problem.add_fluent(reached, default_initial_value=False)
        for index, clause in enumerate(clauses):
            action = InstantaneousAction(f"{REACH_GOAL}{index}", _env=self.env)
            for literal in sorted(clause, key=lambda lit: (lit.fact, lit.positive)):
                args = [objects[a] for a in literal.fact[1:]]
                fluent = self.fluents[literal.fact[0]] if literal.positive else complements[literal.fact[0]]
                action.add_precondition(fluent(*args))
            action.add_effect(reached(), True)
            problem.add_action(action)
        problem.add_goal(reached())
        return problem

    def _fact(self, fact: Fact, objects: Mapping[str, Object]) -> FNode:
        return self.fluents[fact[0]](*(objects[arg] for arg in fact[1:]))




def skill_of(action: str, args: Sequence[str], object_category: Mapping[str, str], domain: Domain = DOMAIN) -> str | None:
    """The agent's skill for one step of a plan over this domain; None for a compiled goal's reach_goal step."""
    if action.startswith(REACH_GOAL):
        return None
    for lifted in lifted_skills(domain):
        if lifted.name == action:
            return spoken_skill(lifted.skill, dict(zip((name for name, _ in lifted.parameters), args)), object_category)
    raise ValueError(f"not an action of the langbench domain: {action!r}")


def _located(clauses: list[frozenset[Literal]], locations: Sequence[str]) -> list[frozenset[Literal]]:
    """The clauses with each `not robot_at X` replaced by `robot_at Y` for every other location Y.

    The robot is always at exactly one location, so this is an equivalence. It spares robot_at a
    complement fluent, which the lifted nav could not keep right: nav(?x, ?x) would add and delete
    the same complement fact.
    """
    result: list[frozenset[Literal]] = []
    for clause in clauses:
        away = {lit.fact[1] for lit in clause if lit.fact[0] == "robot_at" and not lit.positive}
        if not away:
            result.append(clause)
            continue
        rest = frozenset(lit for lit in clause if lit.fact[0] != "robot_at" or lit.positive)
        if any(lit.fact[0] == "robot_at" for lit in rest):  # a positive robot_at already says where
            result.append(rest)
            continue
        result += [rest | {Literal(("robot_at", where), True)} for where in locations if where not in away]
    return list(dict.fromkeys(result))


def _decided(
    clause: Iterable[Literal], initial: frozenset[Fact], objects: Mapping[str, Object], types: Mapping[str, Type], domain: Domain,
) -> frozenset[Literal] | None:
    """The clause without literals no action can change (decided by the start state), None if one is false."""
    kept = set()
    for literal in clause:
        if _expressible(literal.fact, objects, types, domain):
            kept.add(literal)
        elif (literal.fact in initial) != literal.positive:
            return None
    return frozenset(kept)


def _expressible(fact: Fact, objects: Mapping[str, Object], types: Mapping[str, Type], domain: Domain) -> bool:
    signature = domain.predicates.get(fact[0])
    if signature is None or len(signature) != len(fact) - 1:
        return False
    kinds = (types[type_name] for _, type_name in signature)
    return all(arg in objects and kind.is_compatible(objects[arg].type) for arg, kind in zip(fact[1:], kinds))
