"""The instruction space lists each distinct sentence exactly once, and grounding a choice writes that sentence."""

from __future__ import annotations

import numpy as np
import pytest

from langbench.grounding import GroundingContext, ground_template
from langbench.grounding.bind import partners
from langbench.grounding.space import instruction_space, library_space
from langbench.grounding.surface import noun_forms, realise
from langbench.templates import Template, load_library
from langbench.world import load_catalogue

CATALOGUE = load_catalogue()
TRAIN = load_library().for_dataset("train")
FEW = ("knife", "scissors")


def symmetric() -> Template:
    return Template.model_validate({
        "family": "pair", "dataset": "train", "type": "move_two",
        "placeholders": {"a": {"type": "fruit"}, "b": {"type": "fruit"}, "s": {"type": "surface", "hidden": True}},
        "distinct": [["a", "b"]],
        "starts": [{"object": "a", "at": "s"}, {"object": "b", "at": "s"}],
        "goal": "(and (exists (?x - {a}) (holding ?x)) (exists (?y - {b}) (on_top ?y {s})))",
        "phrasings": ["Hold {a:a} and {b:a}.", "Hold {b:a} and {a:a}", "hold the {a} or the {b}."],
    })


def test_surface_forms_are_all_different_words() -> None:
    """The space's exactness rests on this: no two (entity, form) pairs read the same."""
    strings = [form for entity in (*CATALOGUE.categories, *CATALOGUE.receptacles) for form in noun_forms(entity, CATALOGUE).values()]
    assert len(strings) == len(set(strings))


def test_symmetric_phrasings_are_counted_once() -> None:
    space = instruction_space(symmetric(), CATALOGUE, ("apple", "pear", "plum"))
    sentences = [realise(symmetric().phrasings[p], b, CATALOGUE) for p, b in space]
    assert len(sentences) == len(set(sentences)) == 6 + 6  # the two "and" phrasings coincide; "or" gives 6 more


def test_space_is_exactly_the_distinct_sentences_of_the_train_families() -> None:
    space = library_space(TRAIN, CATALOGUE, FEW)
    by_family = {t.family: t for t in TRAIN}
    sentences = [realise(by_family[f].phrasings[p], b, CATALOGUE) for f, p, b in space]
    assert len(sentences) == len(set(sentences)) == len(space)
    # brute force over every phrasing and every satisfying binding of the shown placeholders
    expected = set()
    for template in TRAIN:
        pools = {n: [e for e in (*FEW, *CATALOGUE.receptacles) if e in _pool(template, n)] for n in template.placeholders}
        for binding in _bindings(template, pools):
            for index, phrasing in enumerate(template.phrasings):
                expected.add(realise(phrasing, binding, CATALOGUE))
    assert set(sentences) == expected


def _pool(template: Template, name: str) -> set[str]:
    from langbench.grounding.bind import candidates

    return set(candidates(template, name, CATALOGUE, FEW))


def _bindings(template: Template, pools: dict[str, list[str]]):  # type: ignore[no-untyped-def]
    names = list(template.placeholders)

    def extend(i: int, chosen: dict[str, str]):  # type: ignore[no-untyped-def]
        if i == len(names):
            yield {n: chosen[n] for n in template.shown}
            return
        for entity in pools[names[i]]:
            if all(chosen.get(o) != entity for o in partners(template, names[i])):
                yield from extend(i + 1, {**chosen, names[i]: entity})

    return extend(0, {})


def test_full_train_space_is_big_enough_and_indexes_both_ends() -> None:
    space = library_space(TRAIN, CATALOGUE, CATALOGUE.training_categories)
    assert len(space) >= 150_000
    family, phrasing, binding = space[-1]
    assert space[len(space) - 1] == (family, phrasing, binding)
    with pytest.raises(IndexError):
        space[len(space)]
    heldout = set(CATALOGUE.heldout_categories)
    rng = np.random.default_rng(0)
    for index in rng.integers(len(space), size=200):
        assert not heldout & set(space[int(index)][2].values())


@pytest.mark.parametrize("template", TRAIN, ids=lambda t: t.family)
def test_grounding_a_choice_writes_its_sentence_and_samples_the_hidden_rest(template: Template) -> None:
    space = instruction_space(template, CATALOGUE, CATALOGUE.training_categories)
    context = GroundingContext(tuple(CATALOGUE.receptacles))
    rng = np.random.default_rng(1)
    for index in rng.integers(len(space), size=5):
        phrasing, shown = space[int(index)]
        task = ground_template(template, CATALOGUE, rng, CATALOGUE.training_categories, context, choice=(phrasing, shown))
        binding = dict(task.binding)
        assert task.phrasing_index == phrasing and {n: binding[n] for n in shown} == shown
        assert task.instruction == realise(template.phrasings[phrasing], shown, CATALOGUE)
        for a, b in template.distinct:
            assert binding[a] != binding[b]
