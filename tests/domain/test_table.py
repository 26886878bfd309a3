"""Every model derived from the skill table makes the table's transitions, one by one, on random states.

The reference is `attempt_skill` reading the table. The planner's ground STRIPS operators
(`ground_skills`) and the PDDL domain written from the unified-planning model (grounded back by
pyperplan's own parser) must give the same successor for every skill in every state hypothesis
draws, not only plans of the same length. The fast paths are held to it in test_fast_paths.py.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from hypothesis import given, settings
from pyperplan.grounding import ground
from pyperplan.pddl.parser import Parser

from langbench.domain import DOMAIN, HAND_EMPTY, Failure, SceneSymbols, action_space_names, attempt_skill, ground_skills
from langbench.env.actions import build_actions
from langbench.runs.llm.parser import SkillParser
from langbench.logic import Fact
from langbench.pddl import DomainModel
from langbench.pddl.export import domain_text, problem_texts
from langbench.planning.task import Literal, fact_name
from langbench.world import load_catalogue
from tests.domain.strategies import CATEGORIES, scenes

CATALOGUE = load_catalogue()
MODEL = DomainModel(CATALOGUE)
Transition = tuple[frozenset[str], frozenset[str], frozenset[str]]  # precondition, add, delete as fact names


def every_skill(symbols: SceneSymbols) -> list[str]:
    names = [*symbols.receptacles, "ghost"]
    return [f"{skill.name}({value})" for skill in DOMAIN.skills for value in (CATEGORIES if skill.name == "pick" else names)]


def test_every_parameter_is_named_or_bound_by_a_condition() -> None:
    for skill in DOMAIN.skills:
        bound = {skill.named} | {name for condition in skill.pre for name in condition.fact[1:]}
        assert bound == {name for name, _ in skill.parameters}, skill.name
        for condition in skill.pre:
            assert condition.fact[0] in DOMAIN.predicates or condition.failure is not None, condition


@settings(max_examples=300, deadline=None)
@given(scenes())
def test_the_ground_operators_make_the_table_transitions(scene: tuple[frozenset[Fact], SceneSymbols]) -> None:
    """A skill fails exactly when none of its operators applies; otherwise its first (smallest id) gives the successor."""
    facts, symbols = scene
    operators = ground_skills(symbols, symbols.object_category)
    for skill in every_skill(symbols):
        expected = attempt_skill(facts, skill, symbols)
        applicable = sorted((op for op in operators if op.skill == skill and op.pre <= facts), key=lambda op: op.name)
        if isinstance(expected, Failure) or expected == facts:  # nav to where the robot stands has no operator
            assert not applicable, skill
            continue
        assert applicable, skill
        assert (facts - applicable[0].delete) | applicable[0].add == expected, skill
        for op in applicable:  # pick(apple) from another apple of the same place: a state the same skill reaches there
            assert (facts - op.delete) | op.add != facts, op.name


def normalised(pre: frozenset[str], add: frozenset[str], delete: frozenset[str]) -> Transition:
    """The STRIPS normal form pyperplan grounds to: a fact both added and deleted stays, one already required is not added."""
    return pre, add - pre, delete - add


def pddl_transitions(facts: frozenset[Fact], symbols: SceneSymbols) -> set[Transition]:
    """The operators pyperplan grounds from our domain.pddl and a problem of this scene (every operator kept)."""
    kinds = {r: "container" if r in symbols.containers else "surface" for r in symbols.receptacles}
    problem = MODEL.problem("scene", symbols.object_category, kinds, facts, [frozenset({Literal(HAND_EMPTY, True)})])
    with tempfile.TemporaryDirectory() as scratch:
        domain, text = Path(scratch) / "domain.pddl", Path(scratch) / "problem.pddl"
        domain.write_text(domain_text(MODEL))
        text.write_text(problem_texts(problem)[1])
        parser = Parser(str(domain), str(text))
        task = ground(parser.parse_problem(parser.parse_domain()), remove_irrelevant_operators=False)
    found = {normalised(frozenset(op.preconditions), frozenset(op.add_effects), frozenset(op.del_effects)) for op in task.operators}
    return {t for t in found if t[1] or t[2]}  # nav from a receptacle to itself changes nothing


@settings(max_examples=30, deadline=None)
@given(scenes())
def test_the_pddl_domain_grounds_to_the_table_operators(scene: tuple[frozenset[Fact], SceneSymbols]) -> None:
    facts, symbols = scene
    ours = {normalised(*(frozenset(map(fact_name, part)) for part in (op.pre, op.add, op.delete)))
            for op in ground_skills(symbols, symbols.object_category)}
    assert pddl_transitions(facts, symbols) == ours


def test_the_action_list_keeps_the_order_shards_and_checkpoints_were_made_with() -> None:
    receptacles = list(CATALOGUE.receptacles)
    containers = [name for name, r in CATALOGUE.receptacles.items() if r.opens]
    expected = [*(f"nav({r})" for r in receptacles), *(f"pick({c})" for c in CATALOGUE.categories),
                *(f"place({r})" for r in receptacles), *(f"open({r})" for r in containers), *(f"close({r})" for r in containers), "STOP"]
    assert action_space_names(CATALOGUE) == expected
    assert [a.name for a in build_actions(CATALOGUE)] == expected


def test_every_verb_of_the_table_parses_to_its_skill() -> None:
    parser = SkillParser(CATALOGUE, action_space_names(CATALOGUE))
    for skill in DOMAIN.skills:
        argument = next(iter(CATALOGUE.categories)) if skill.name == "pick" else "fridge"
        for verb in (skill.name, skill.taught_verb, *skill.verbs):
            assert parser.parse(f"{verb}({argument})").skills == (f"{skill.name}({argument})",), verb
        if skill.verb_names_argument:
            assert parser.parse(f"{skill.name}_fridge()").skills == (f"{skill.name}(fridge)",)
