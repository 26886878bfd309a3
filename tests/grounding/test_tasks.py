"""What grounded tasks promise the scene: true distractors, exact counts, the conditional's coin, no held-out targets."""

from __future__ import annotations

import numpy as np
import pytest

from langbench.grounding import ground_template
from langbench.logic import placeholders
from langbench.episodes.splits import CategorySet, load_splits
from langbench.templates import load_library

LIBRARY = load_library()


@pytest.mark.parametrize("template", LIBRARY.templates, ids=lambda t: t.family)
def test_every_object_a_sentence_names_is_placed_where_it_says(template) -> None:  # type: ignore[no-untyped-def]
    """Text about a placeholder outside the goal (a distractor) is only true if the scene puts it there."""
    outside_goal = set(template.shown) - placeholders(template.goal_tree)
    for name in outside_goal:
        entries = [s for s in template.starts if name in (s.object, s.at)]
        assert entries and all(s.count[0] >= 1 for s in entries), (template.family, name)


@pytest.mark.parametrize("template", LIBRARY.for_dataset("irrelevant_text"), ids=lambda t: t.family)
def test_distractor_sentence_is_true_in_the_scene(template, catalogue, context) -> None:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(2)
    for _ in range(40):
        task = ground_template(template, catalogue, rng, catalogue.training_categories, context)
        binding = dict(task.binding)
        distractor, place = binding["distractor"], binding["distractor_place"]
        assert distractor != binding["object"]
        assert any(r.category == distractor and r.receptacle == place and r.count >= 1 for r in task.requests)
        assert distractor in task.avoid_in_clutter  # "the ball on the sofa" stays the only ball
        noun = catalogue.categories[distractor].noun
        assert noun in task.instruction and f"the {catalogue.noun(place)}" in task.instruction
        assert distractor not in str(task.goal)


@pytest.mark.parametrize("template", LIBRARY.for_dataset("multiple_objects"), ids=lambda t: t.family)
def test_all_the_x_has_one_or_two_instances_and_no_others(template, catalogue, context) -> None:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(4)
    totals = set()
    for _ in range(60):
        task = ground_template(template, catalogue, rng, catalogue.training_categories, context)
        category = dict(task.binding)["object"]
        totals.add(sum(r.count for r in task.requests if r.category == category))
        assert category in task.avoid_in_clutter
    assert totals == {1, 2}


@pytest.mark.parametrize("template", LIBRARY.for_dataset("conditional_instructions"), ids=lambda t: t.family)
def test_a_conditional_family_starts_in_one_state_and_its_twin_in_the_other(template, catalogue, context) -> None:  # type: ignore[no-untyped-def]
    """The mix gives each family exactly its share, so twins make the container open in exactly half the episodes."""
    rng = np.random.default_rng(6)
    opened = 0
    for _ in range(40):
        task = ground_template(template, catalogue, rng, catalogue.training_categories, context)
        binding = dict(task.binding)
        assert task.opened <= {binding["container"]}
        opened += bool(task.opened)
        assert {binding["first"], binding["second"]} <= task.avoid_in_clutter
    assert opened == (40 if template.family.endswith("_starts_open") else 0)
    twin = LIBRARY.by_family()[template.family.replace("_starts_open", "_starts_X").replace("_starts_shut", "_starts_open").replace("_starts_X", "_starts_shut")]
    assert (twin.phrasings, twin.goal, twin.type) == (template.phrasings, template.goal, template.type)
    assert twin.start_open["container"] == 1.0 - template.start_open["container"]


def test_close_and_take_out_start_with_the_container_open(catalogue, context) -> None:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(0)
    for family in ("close_container", "take_out_and_close"):
        task = ground_template(LIBRARY.by_family()[family], catalogue, rng, catalogue.training_categories, context)
        assert task.opened == {dict(task.binding)["container"]}


def test_held_out_objects_are_never_training_targets(catalogue, context) -> None:  # type: ignore[no-untyped-def]
    for spec in load_splits().values():
        if "train" in spec.datasets:  # train phrasings: training objects, or only held-out ones in unseen houses (Novel Objects)
            assert spec.categories is CategorySet.TRAINING or (spec.categories is CategorySet.HELDOUT and spec.houses != "train"), spec.name
    rng = np.random.default_rng(9)
    heldout = set(catalogue.heldout_categories)
    train = LIBRARY.by_family()["move_hidden_source"]
    placeholders = {**train.placeholders, "object": train.placeholders["object"].model_copy(update={"heldout": True})}
    template = train.model_copy(update={"placeholders": placeholders})
    for _ in range(30):  # even offered every category, a `heldout` placeholder takes only held-out ones
        task = ground_template(template, catalogue, rng, tuple(catalogue.categories), context)
        assert dict(task.binding)["object"] in heldout


@pytest.mark.parametrize("family", ["conditional_open_starts_open", "conditional_open_starts_shut", "conditional_closed_starts_open",
                                    "conditional_closed_starts_shut"])
def test_conditional_cannot_be_won_by_flipping_the_container(family, catalogue, context) -> None:  # type: ignore[no-untyped-def]
    """Closing an open container and then doing the other branch's move is a failure, not a success."""
    from langbench.logic import evaluate

    template = load_library().by_family()[family]
    rng = np.random.default_rng(3)
    for _ in range(20):
        task = ground_template(template, catalogue, rng, catalogue.training_categories, context)
        binding = dict(task.binding)
        container = binding["container"]
        first, second = f"{binding['first']}_1", f"{binding['second']}_1"
        members = {binding["first"]: (first,), binding["second"]: (second,)}
        started_open = container in task.opened
        start = {("on_top", first, binding["first_source"]), ("on_top", second, binding["second_source"])}
        state = lambda is_open: {("opened" if is_open else "closed", container)}  # noqa: E731
        move_first = (start - {("on_top", first, binding["first_source"])}) | {("on_top", first, binding["first_target"])}
        move_second = (start - {("on_top", second, binding["second_source"])}) | {("on_top", second, binding["second_target"])}
        assert started_open == family.endswith("starts_open")
        first_when = family.startswith("conditional_open") == started_open  # the branch the start state asks for
        right, wrong = (move_first, move_second) if first_when else (move_second, move_first)
        assert evaluate(task.goal, right | state(started_open), members)
        assert not evaluate(task.goal, wrong | state(not started_open), members)  # flipped, then the other branch
        assert not evaluate(task.goal, wrong | state(started_open), members)
