"""Referring expressions pick out one category in the scene; positions one receptacle; uses one object."""

from __future__ import annotations

import numpy as np
import pytest

from langbench.errors import Rejection, RejectionReason
from langbench.grounding import GroundingContext, ground_template
from langbench.grounding.referring import ATTRIBUTES, GROUP_HEADS, descriptions
from langbench.grounding.spatial import position_phrases
from langbench.templates import load_library

LIBRARY = load_library()


def fits(category, words: tuple[str, ...], head: str | None) -> bool:  # type: ignore[no-untyped-def]
    values = {getattr(category, a) for a in ATTRIBUTES}
    return set(words) <= values and (head is None or category.group == head)


def test_every_group_has_a_head_noun(catalogue) -> None:  # type: ignore[no-untyped-def]
    assert set(catalogue.groups) <= set(GROUP_HEADS)


@pytest.mark.parametrize("name", [
    "ball", "clamp", "hammer", "screwdriver", "padlock", "scissors", "block", "drill", "spatula", "knife", "spoon",
    "plate", "sponge", "cleanser", "plum", "pear", "peach", "apple", "lemon", "can", "box", "banana", "strawberry",
    "lego", "rubiks_cube", "book", "bowl", "cup",
])
def test_descriptions_fit_the_target_and_list_every_look_alike(catalogue, name: str) -> None:  # type: ignore[no-untyped-def]
    found = descriptions(name, catalogue)
    assert found, name
    for description in found:
        fitting = {n for n, c in catalogue.categories.items() if fits(c, description.words, description.head)}
        assert name in fitting and fitting - {name} == description.rivals


def test_round_red_fruit_is_the_apple(catalogue) -> None:  # type: ignore[no-untyped-def]
    by_text = {d.forms()[None]: d for d in descriptions("apple", catalogue)}
    assert by_text["round red fruit"].rivals == frozenset()
    assert by_text["red fruit"].rivals == {"strawberry"}
    assert by_text["round red fruit"].forms()["a"] == "a round red fruit"


@pytest.mark.parametrize("template", LIBRARY.for_dataset("referring_expressions"), ids=lambda t: t.family)
def test_described_object_is_the_only_fit_in_the_scene(template, catalogue, context) -> None:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(3)
    for _ in range(60):
        task = ground_template(template, catalogue, rng, catalogue.training_categories, context)
        target = dict(task.binding)["object"]
        used = [d for d in descriptions(target, catalogue) if d.forms()[None] in task.instruction]
        description = max(used, key=lambda d: len(d.forms()[None]))
        in_scene = {r.category for r in task.requests} | (set(catalogue.training_categories) - task.avoid_in_clutter)
        fitting = {c for c in in_scene if fits(catalogue.categories[c], description.words, description.head)}
        assert fitting == {target}, task.instruction
        assert catalogue.categories[target].noun not in task.instruction


def test_position_phrases_name_exactly_one_receptacle(catalogue, context) -> None:  # type: ignore[no-untyped-def]
    # right of the fridge would pick it out too, but nothing stands left of the fridge: the direction would not decide
    assert position_phrases("left_counter", catalogue, context) == ["surface to the left of the sink"]
    owners: dict[str, str] = {}
    for receptacle in catalogue.receptacles:
        for phrase in position_phrases(receptacle, catalogue, context):
            assert owners.setdefault(phrase, receptacle) == receptacle


def test_an_anchor_serves_only_when_its_other_neighbour_fits_the_words_too(catalogue, context) -> None:  # type: ignore[no-untyped-def]
    """The sink stands between two counters; the tv stand between the sofa and the black table (both surfaces)."""
    assert position_phrases("right_counter", catalogue, context) == ["surface to the right of the sink"]
    assert position_phrases("right_counter", catalogue, context, taken={"left_counter"}) == []  # the rival is the source
    assert position_phrases("left_drawer", catalogue, context) == []  # right_counter's other side is a surface, not a container
    for receptacle in catalogue.receptacles:
        for phrase in position_phrases(receptacle, catalogue, context):
            side, anchor_noun = phrase.split(" to the ")[1].split(" of the ")
            anchor = next(n for n in context.receptacles if catalogue.noun(n) == anchor_noun)
            left, right = context.neighbours[anchor]
            other = right if side == "left" else left
            assert other is not None and catalogue.receptacle_type(other) == catalogue.receptacle_type(receptacle)


def test_spatial_template_rejects_a_receptacle_without_neighbours(catalogue) -> None:  # type: ignore[no-untyped-def]
    template = LIBRARY.by_family()["spatial_target"]
    lonely = GroundingContext(tuple(catalogue.receptacles), {name: (None, None) for name in catalogue.receptacles})
    with pytest.raises(Rejection) as rejection:
        ground_template(template, catalogue, np.random.default_rng(0), catalogue.training_categories, lonely)
    assert rejection.value.reason is RejectionReason.NO_NEIGHBOUR


def test_spatial_instruction_describes_the_bound_target(catalogue, context) -> None:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(5)
    for _ in range(30):
        task = ground_template(LIBRARY.by_family()["spatial_target"], catalogue, rng, catalogue.training_categories, context)
        target = dict(task.binding)["target"]
        assert any(p in task.instruction for p in position_phrases(target, catalogue, context))
        assert f"the {catalogue.noun(target)}." not in task.instruction


@pytest.mark.parametrize("template", LIBRARY.for_dataset("context"), ids=lambda t: t.family)
def test_context_names_a_use_of_the_object_and_not_the_object(template, catalogue, context) -> None:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(8)
    for _ in range(30):
        task = ground_template(template, catalogue, rng, catalogue.training_categories, context)
        category = catalogue.categories[dict(task.binding)["object"]]
        assert any(use in task.instruction for use in category.uses)
        assert f"the {category.noun} " not in task.instruction and f"a {category.noun} " not in task.instruction


def test_no_use_names_any_object(catalogue) -> None:  # type: ignore[no-untyped-def]
    import re

    nouns = {w for c in catalogue.categories.values() for w in (c.noun.lower(), c.plural_noun.lower())}
    for category in catalogue.categories.values():
        for use in category.uses:
            assert not [n for n in nouns if re.search(rf"\b{re.escape(n)}\b", use.lower())], (category.name, use)


@pytest.mark.parametrize("template", [*LIBRARY.for_dataset("referring_expressions"), *LIBRARY.for_dataset("context")],
                         ids=lambda t: t.family)
def test_every_referring_and_context_phrasing_names_only_the_target(template, catalogue, context) -> None:  # type: ignore[no-untyped-def]
    """The words never say where the object lies: in every phrasing the one receptacle named is the target."""
    import re

    rng = np.random.default_rng(22)
    for phrasing in range(len(template.phrasings)):
        for _ in range(6):
            task = ground_template(template, catalogue, rng, catalogue.training_categories, context, phrasing_index=phrasing)
            binding = dict(task.binding)
            named = {r for r, receptacle in catalogue.receptacles.items()
                     if re.search(rf"\b{re.escape(receptacle.noun)}\b", task.instruction, re.IGNORECASE)}
            assert named == {binding["target"]}, task.instruction
            assert [request.receptacle for request in task.requests] == [binding["source"]] != [binding["target"]]


def test_a_context_scene_holds_no_other_category_that_serves_the_situation(catalogue, context) -> None:  # type: ignore[no-untyped-def]
    template = LIBRARY.by_family()["context_bring"]
    for obj, other in (("sponge", "cleanser"), ("block", "lego"), ("screwdriver", "drill")):
        task = ground_template(template, catalogue, np.random.default_rng(0), catalogue.training_categories, context,
                               choice=(0, {"object": obj, "target": "sofa"}))
        assert other in task.avoid_in_clutter and obj in task.avoid_in_clutter
