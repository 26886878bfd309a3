"""The goal tree: JSON and PDDL round trips, evaluation, placeholders."""

from __future__ import annotations

import pytest
from hypothesis import given, strategies as st

from langbench.errors import GoalError
from langbench.logic import Atom, evaluate, from_json, parse_goal, placeholders, substitute, to_json, to_pddl
from tests.strategies import goal_trees

names = st.sampled_from(["apple_1", "cup_2", "sink", "fridge", "?x", "?y", "{object}", "{target}"])
types = st.sampled_from(["apple", "fruit", "pickable_object", "surface", "{object}"])
predicates = st.sampled_from(["on_top", "inside", "holding", "opened", "robot_at"])
atoms = st.builds(lambda p, args: Atom(p, tuple(args)), predicates, st.lists(names, min_size=1, max_size=2))
trees = goal_trees(atoms, 8, st.sampled_from(["?x", "?y"]), types, types)


@given(trees)
def test_json_round_trip(tree) -> None:
    assert from_json(to_json(tree)) == tree


@given(trees)
def test_pddl_text_round_trip(tree) -> None:
    assert parse_goal(to_pddl(tree)) == tree


def test_evaluate_quantifiers_over_members() -> None:
    members = {"apple": ("apple_1", "apple_2"), "fruit": ("apple_1", "apple_2")}
    some = parse_goal("(exists (?x - apple) (on_top ?x sink))")
    every = parse_goal("(forall (?x - fruit) (on_top ?x sink))")
    none = parse_goal("(not (exists (?x - apple) (on_top ?x sofa)))")
    state = {("on_top", "apple_1", "sink"), ("on_top", "apple_2", "sofa")}
    assert evaluate(some, state, members)
    assert not evaluate(every, state, members)
    assert not evaluate(none, state, members)
    assert evaluate(every, {("on_top", "apple_1", "sink"), ("on_top", "apple_2", "sink")}, members)
    assert evaluate(parse_goal("(forall (?x - plum) (on_top ?x sink))"), state, members)  # vacuous


def test_substitute_fills_placeholders_in_terms_and_types() -> None:
    goal = parse_goal("(exists (?x - {object}) (on_top ?x {target}))")
    assert placeholders(goal) == {"object", "target"}
    grounded = substitute(goal, {"object": "apple", "target": "sink"})
    assert to_pddl(grounded) == "(exists (?x - apple) (on_top ?x sink))"
    assert placeholders(grounded) == set()


@pytest.mark.parametrize("text", ["", "(and (on_top a b)", "(on_top a b))", "(exists (?x apple) (p ?x))", "(not)", "((a))"])
def test_malformed_goal_text_is_a_goal_error(text: str) -> None:
    with pytest.raises(GoalError):
        parse_goal(text)


@pytest.mark.parametrize("data", [[], {"atom": 3}, {"bogus": []}, {"exists": {"var": "?x"}}, {"and": [], "or": []}])
def test_malformed_goal_json_is_a_goal_error(data) -> None:
    with pytest.raises(GoalError):
        from_json(data)
