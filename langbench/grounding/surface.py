"""Turn a phrasing and a binding into an English sentence: articles by sound, plurals, capitals, final stop."""

from __future__ import annotations

import re
from collections.abc import Mapping

from langbench.templates.schema import FIELD
from langbench.world import Catalogue, plural

Forms = Mapping[str | None, str]

# Spellings whose first letter misleads about the first sound: "a one-handed", "an hour".
_CONSONANT_SOUND = ("one", "once", "uni", "use", "usu", "ute", "eu", "ewe", "ubiq")
_VOWEL_SOUND = ("hour", "honest", "honour", "honor", "heir")
_SENTENCE_START = re.compile(r"(^|[.!?]\s+)([a-z])")


def article_for(phrase: str) -> str:
    """'a' or 'an' for a phrase, by the sound of its first word ('an oval', 'a one-piece', 'an hour')."""
    word = phrase.split(" ", 1)[0].lower()
    if word.startswith(_VOWEL_SOUND):
        return "an"
    if word.startswith(_CONSONANT_SOUND):
        return "a"
    return "an" if word[:1] in "aeiou" and word[:1] != "" else "a"


def noun_forms(entity: str, catalogue: Catalogue) -> dict[str | None, str]:
    """The surface forms of one bound entity by its catalogue name: bare, with article, plural."""
    if entity in catalogue.categories:
        category = catalogue.categories[entity]
        return {None: category.noun, "a": category.with_article, "plural": category.plural_noun}
    noun = catalogue.noun(entity)
    return {None: noun, "a": f"{article_for(noun)} {noun}", "plural": plural(noun)}


def sentence_case(text: str) -> str:
    """Whitespace collapsed, each sentence starting with a capital, a final stop added if missing."""
    text = " ".join(text.split())
    if text and text[-1] not in ".!?":
        text += "."
    return _SENTENCE_START.sub(lambda m: m.group(1) + m.group(2).upper(), text)


def realise(
    phrasing: str,
    binding: Mapping[str, str],
    catalogue: Catalogue,
    named: Mapping[str, Forms] | None = None,
) -> str:
    """The grounded sentence; `named` overrides the forms of placeholders not named by their noun."""
    named = named or {}

    def fill(match: re.Match[str]) -> str:
        forms = named.get(match.group(1)) or noun_forms(binding[match.group(1)], catalogue)
        return forms[match.group(2)]

    return sentence_case(FIELD.sub(fill, phrasing))
