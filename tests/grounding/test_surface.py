"""Every phrasing of every family, grounded on sampled entities, is a well-formed English sentence."""

from __future__ import annotations

import re
import zlib

import numpy as np
import pytest

from langbench.grounding import GroundingContext, ground_template
from langbench.grounding.surface import article_for, realise, sentence_case
from langbench.templates import Template, load_library

LIBRARY = load_library()
SAMPLES = 6


def expected_article(word: str) -> str:
    """An independent by-sound rule for the words our catalogue and descriptions use."""
    lower = word.lower()
    if lower.startswith(("one", "uni", "use", "eu")):
        return "a"
    if lower.startswith(("hour", "honest", "heir")):
        return "an"
    return "an" if lower[0] in "aeiou" else "a"


@pytest.mark.parametrize("phrase, article", [
    ("apple", "an"), ("lemon", "a"), ("orange", "an"), ("hour", "an"), ("honest fruit", "an"),
    ("one-handed tool", "a"), ("unicorn", "a"), ("oval yellow fruit", "an"), ("umbrella", "an"), ("padlock", "a"),
])
def test_article_by_sound(phrase: str, article: str) -> None:
    assert article_for(phrase) == article


def test_catalogue_words(catalogue) -> None:  # type: ignore[no-untyped-def]
    assert catalogue.categories["padlock"].with_article == "a padlock"
    assert catalogue.categories["knife"].plural_noun == "knives"
    assert catalogue.categories["scissors"].with_article == "a pair of scissors"
    assert catalogue.categories["scissors"].plural_noun == "pairs of scissors"
    assert catalogue.categories["rubiks_cube"].plural_noun == "Rubik's cubes"


def test_sentence_case() -> None:
    assert sentence_case("there is a cup.  put it away") == "There is a cup. Put it away."
    assert sentence_case("is it open? then close it") == "Is it open? Then close it."


def test_all_the_knives(catalogue) -> None:  # type: ignore[no-untyped-def]
    assert realise("put all the {x:plural} on the {y}", {"x": "knife", "y": "tv_stand"}, catalogue) == "Put all the knives on the TV stand."


def grounded(template: Template, catalogue, context: GroundingContext):  # type: ignore[no-untyped-def]
    categories = catalogue.heldout_categories if template.dataset == "novel_objects" else catalogue.training_categories
    rng = np.random.default_rng(zlib.crc32(template.family.encode()))  # never hash(): it changes per process
    for index in range(len(template.phrasings)):
        for _ in range(SAMPLES):
            yield ground_template(template, catalogue, rng, categories, context, phrasing_index=index)


@pytest.mark.parametrize("template", LIBRARY.templates, ids=lambda t: t.family)
def test_every_phrasing_reads_as_english(template: Template, catalogue, context) -> None:  # type: ignore[no-untyped-def]
    plurals = {c.plural_noun for c in catalogue.categories.values()}
    for task in grounded(template, catalogue, context):
        text = task.instruction
        assert text[0].isupper() and text[-1] in ".?!", text
        assert "  " not in text and "{" not in text and "}" not in text, text
        assert not re.search(r"\s[,.;:?!]", text), text
        for sentence in re.split(r"(?<=[.?!])\s+", text):
            assert sentence[0].isupper(), text
        for article, word in re.findall(r"\b([Aa]n?) ([\w'-]+)", text):
            assert article.lower() == expected_article(word), text
        for match in re.finditer(r"\b[Aa]ll (?:of )?the ", text):
            rest = text[match.end():]
            assert any(rest.startswith(p + " ") for p in plurals), text  # "all the knives", never "all the knife"


def test_known_defects_cannot_happen(catalogue, context) -> None:  # type: ignore[no-untyped-def]
    texts = [task.instruction for template in LIBRARY for task in grounded(template, catalogue, context)]
    assert not any("an padlock" in t.lower() or re.search(r"\ball (the )?cup\b", t) for t in texts)
    assert any("a padlock" in t.lower() for t in texts)
