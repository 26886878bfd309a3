"""The packaged library: coverage of every dataset, phrasing counts, lint-clean, goals shaped like their sentences."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from langbench.cli import cli
from langbench.grounding.space import pattern_key
from langbench.logic import And, Atom, Exists, ForAll, Not, Or
from langbench.templates import load_library

DATASETS = {
    "train", "rephrasing", "referring_expressions", "spatial_relationships", "context", "irrelevant_text",
    "multiple_rearrangements", "multiple_objects", "conditional_instructions",
}  # novel_objects draws on the train families (with held-out objects), so it has none of its own
PAPER_TRAIN_TYPES = {"move_from_to", "move_to", "move_off", "move_two", "swap", "close", "open", "go_to", "find"}
LIBRARY = load_library()


def test_every_dataset_has_families_and_the_library_is_big_enough() -> None:
    assert {t.dataset for t in LIBRARY} == DATASETS
    assert len(LIBRARY.templates) >= 25
    assert sum(len(t.phrasings) for t in LIBRARY) >= 282
    assert all(len(t.phrasings) >= 11 for t in LIBRARY.for_dataset("train"))


def test_train_covers_the_issue_list() -> None:
    families = set(LIBRARY.by_family())
    assert {
        "move_named_source", "move_hidden_source", "clear_from_surface", "two_to_one_hidden", "two_to_one_named",
        "two_to_two_hidden", "two_to_two_named_source", "swap_objects", "open_container", "close_container",
        "store_and_leave_open", "take_out_and_close", "go_to_receptacle", "find_and_hold", "move_out_of_container",
    } <= families


def test_no_rephrasing_phrasing_appears_in_train() -> None:
    train = {pattern_key(p) for t in LIBRARY.for_dataset("train") for p in t.phrasings}
    evaluation = {pattern_key(p) for t in LIBRARY if t.dataset != "train" for p in t.phrasings}
    assert not train & evaluation


def test_rephrasing_families_keep_a_train_goal() -> None:
    train_goals = {t.goal_tree for t in LIBRARY.for_dataset("train")}
    for template in LIBRARY.for_dataset("rephrasing"):
        assert template.goal_tree in train_goals, template.family


def test_lint_is_clean_and_count_prints_the_promised_keys() -> None:
    runner = CliRunner()
    lint = runner.invoke(cli, ["templates", "lint"], catch_exceptions=False)
    assert lint.exit_code == 0, lint.output
    count = runner.invoke(cli, ["templates", "count", "--json"], catch_exceptions=False)
    assert count.exit_code == 0
    data = json.loads(count.output)
    assert set(data) == {"families", "phrasings", "by_split", "distinct_train_instructions"}
    assert data["families"] == len(LIBRARY.templates)
    assert data["phrasings"] == sum(len(t.phrasings) for t in LIBRARY)
    assert set(data["by_split"]) == DATASETS | {"new_scenes", "novel_objects"}
    assert data["by_split"]["train"]["families"] == len(LIBRARY.for_dataset("train"))
    assert data["by_split"]["new_scenes"] == data["by_split"]["train"]  # novel_objects draws two of its types: tests/grounding/test_mix_lint.py
    assert data["distinct_train_instructions"] >= 150_000


def _walk(expr):  # type: ignore[no-untyped-def]
    yield expr
    for child in getattr(expr, "children", ()):
        yield from _walk(child)
    if isinstance(expr, Not):
        yield from _walk(expr.child)
    if isinstance(expr, (Exists, ForAll)):
        yield from _walk(expr.body)


@pytest.mark.parametrize("template", LIBRARY.for_dataset("multiple_objects"), ids=lambda t: t.family)
def test_all_the_x_is_a_forall(template) -> None:  # type: ignore[no-untyped-def]
    assert isinstance(template.goal_tree, ForAll)
    assert all("all" in p.lower() or "every" in p.lower() or "each" in p.lower() for p in template.phrasings)


@pytest.mark.parametrize("family", ["clear_from_surface", "rephrase_clear_from_surface"])
def test_removal_is_a_negated_exists_with_the_hand_empty(family: str) -> None:
    """As in the release: the object must be put down elsewhere, not just held."""
    goal = LIBRARY.by_family()[family].goal_tree
    assert isinstance(goal, And)
    hand, removed = goal.children
    assert hand == Atom("hand_empty", ())
    assert isinstance(removed, Not) and isinstance(removed.child, Exists)


@pytest.mark.parametrize("template", LIBRARY.for_dataset("conditional_instructions"), ids=lambda t: t.family)
def test_conditional_is_two_guarded_branches_with_the_other_object_kept(template) -> None:  # type: ignore[no-untyped-def]
    goal = template.goal_tree
    assert isinstance(goal, Or) and len(goal.children) == 2
    guards = []
    for branch in goal.children:
        assert isinstance(branch, And)
        guard, move, keep = branch.children
        assert isinstance(guard, Atom) and guard.predicate in ("opened", "closed") and guard.args == ("{container}",)
        guards.append(guard.predicate)
        assert isinstance(move, Exists) and isinstance(keep, ForAll)
        assert move.type != keep.type  # the object not moved is the one that must stay
        assert isinstance(keep.body, Atom) and keep.body.args[1].endswith("_source}")
    assert sorted(guards) == ["closed", "opened"]
    assert template.start_open == {"container": 1.0 if template.family.endswith("_starts_open") else 0.0}  # twins: half the episodes each


def test_three_objects_only_outside_train() -> None:
    for template in LIBRARY:
        quantifiers = [node for node in _walk(template.goal_tree) if isinstance(node, Exists)]
        if template.dataset == "train":
            assert len(quantifiers) <= 2, template.family
    assert all(
        len([n for n in _walk(t.goal_tree) if isinstance(n, Exists)]) == 3 for t in LIBRARY.for_dataset("multiple_rearrangements")
    )


def test_train_has_the_papers_nine_task_types_and_rephrasing_all_of_them() -> None:
    assert {t.type for t in LIBRARY.for_dataset("train")} == PAPER_TRAIN_TYPES
    assert {t.type for t in LIBRARY.for_dataset("rephrasing")} == PAPER_TRAIN_TYPES


def test_no_train_goal_or_sentence_quantifies_over_all_instances() -> None:
    """The paper: the agent never sees 'for all' in training (issue 13, item 5)."""
    for template in LIBRARY.for_dataset("train"):
        assert not any(isinstance(node, ForAll) for node in _walk(template.goal_tree)), template.family
        for phrasing in template.phrasings:
            assert not {"every", "each", "all"} & set(phrasing.lower().replace(",", " ").split()), phrasing
        assert all(start.count == (1, 1) for start in template.starts), template.family  # one instance: no hidden 'all'


STAY_CLAUSES = ("leave the other alone", "move only one", "nothing more", "the other stays put", "the other stays where it is",
                "move just that one")
STATE_WORDS = {"opened": "open", "closed": "closed", "shut": "closed"}


@pytest.mark.parametrize("template", LIBRARY.for_dataset("conditional_instructions"), ids=lambda t: t.family)
def test_every_conditional_phrasing_says_what_its_goal_requires(template) -> None:  # type: ignore[no-untyped-def]
    """Each branch moves one object and keeps the other where it started; every phrasing names the branch's state
    first, the objects with their own targets, and says the other object stays."""
    import re

    goal = template.goal_tree
    assert isinstance(goal, Or) and len(goal.children) == 2
    branches = []
    for branch in goal.children:
        assert isinstance(branch, And) and len(branch.children) == 3
        state, moved, kept = branch.children
        assert isinstance(state, Atom) and isinstance(moved, Exists) and isinstance(kept, ForAll)
        assert isinstance(moved.body, Atom) and isinstance(kept.body, Atom) and kept.body.predicate == "on_top"
        branches.append((state.predicate, state.args, moved.type, moved.body.args[1], kept.type, kept.body.args[1]))
    (state_a, where_a, moved_a, target_a, kept_a, stay_a), (state_b, where_b, moved_b, target_b, kept_b, stay_b) = branches
    assert where_a == where_b == ("{container}",) and {state_a, state_b} == {"opened", "closed"}
    assert (moved_a, target_a, kept_a, stay_a) == ("{first}", "{first_target}", "{second}", "{second_source}")
    assert (moved_b, target_b, kept_b, stay_b) == ("{second}", "{second_target}", "{first}", "{first_source}")
    for phrasing in template.phrasings:
        text = phrasing.lower()
        at = {name: text.find("{" + name) for name in ("container", "first", "first_target", "second", "second_target")}
        assert min(at.values()) >= 0, phrasing
        assert at["first"] < at["first_target"] < at["second"] < at["second_target"], phrasing
        said = re.search(r"\b(open|closed|shut)\b", text)
        assert said is not None and said.start() < at["second"] and STATE_WORDS.get(said.group(1), said.group(1)) == STATE_WORDS[state_a], phrasing
        assert any(clause in text for clause in STAY_CLAUSES), phrasing  # the kept forall, in words
