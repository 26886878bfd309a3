"""Turn a phrasing and a binding into an English sentence: articles, plurals, capital, final stop."""

from __future__ import annotations

from collections.abc import Mapping

from langbench.templates.schema import FIELD
from langbench.world import Catalogue, indefinite, plural


def noun_forms(entity: str, catalogue: Catalogue) -> dict[str | None, str]:
    """The surface forms of one bound entity: bare, with article, plural."""
    if entity in catalogue.categories:
        category = catalogue.categories[entity]
        return {None: category.noun, "a": category.with_article, "plural": category.plural_noun}
    noun = catalogue.noun(entity)
    return {None: noun, "a": indefinite(noun), "plural": plural(noun)}


def realise(phrasing: str, binding: Mapping[str, str], catalogue: Catalogue) -> str:
    """The grounded sentence, starting with a capital letter and ending with punctuation."""
    text = FIELD.sub(lambda m: noun_forms(binding[m.group(1)], catalogue)[m.group(2)], phrasing)
    text = " ".join(text.split())
    if text and text[-1] not in ".!?":
        text += "."
    return text[:1].upper() + text[1:]
