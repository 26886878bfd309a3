"""Referring expressions: name an object by its catalogue appearance so the words pick out its category.

A description is some of the category's attributes (form, colour, material, in the order English
puts adjectives) before a head noun for its group ("round red fruit") or the generic "object".
Every other category the words also fit is a rival: grounding keeps rivals out of the scene, so
in the episode the description names exactly one category.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import numpy as np

from langbench.grounding.surface import article_for
from langbench.world import Catalogue
from langbench.world.catalogue import Category

# Head nouns (singular, plural) for each catalogue group; None is the head that fits every object.
GROUP_HEADS: dict[str | None, tuple[str, str]] = {
    "fruit": ("fruit", "fruits"),
    "tool": ("tool", "tools"),
    "kitchenware": ("kitchen item", "kitchen items"),
    "cleaning": ("cleaning product", "cleaning products"),
    "toy": ("toy", "toys"),
    "household": ("household item", "household items"),
    None: ("object", "objects"),
}
ATTRIBUTES = ("form", "colour", "material")  # adjective order: quality/shape, colour, material
UNSAYABLE = frozenset({"organic"})  # attribute values that make no sense in a description
MAX_RIVALS = 3  # a description may fit at most this many other categories (kept out of the scene)


@dataclass(frozen=True, slots=True)
class Description:
    """Attribute words and a head; `rivals` are the other categories the same words fit."""

    words: tuple[str, ...]
    head: str | None
    rivals: frozenset[str]

    def forms(self) -> dict[str | None, str]:
        singular, plural = GROUP_HEADS[self.head]
        bare = " ".join((*self.words, singular))
        return {None: bare, "a": f"{article_for(bare)} {bare}", "plural": " ".join((*self.words, plural))}


def _fits(category: Category, attributes: tuple[str, ...], words: tuple[str, ...], head: str | None) -> bool:
    if head is not None and category.group != head:
        return False
    return all(getattr(category, attribute) == word for attribute, word in zip(attributes, words))


def descriptions(category: str, catalogue: Catalogue) -> list[Description]:
    """Every description of a category with at most MAX_RIVALS rivals in the whole catalogue, in a stable order."""
    target = catalogue.categories[category]
    found = []
    for size in (1, 2, 3):
        for attributes in combinations(ATTRIBUTES, size):
            words = tuple(getattr(target, attribute) for attribute in attributes)
            if any(word in UNSAYABLE for word in words):
                continue
            for head in (target.group, None):
                if size == 1 and (head is None or attributes == ("form",)):
                    continue  # "red object" or "small fruit" alone say too little to be fair
                rivals = frozenset(
                    name for name, other in catalogue.categories.items()
                    if name != category and _fits(other, attributes, words, head)
                )
                if len(rivals) <= MAX_RIVALS and head in GROUP_HEADS:
                    found.append(Description(words, head, rivals))
    return found


def describe(category: str, catalogue: Catalogue, rng: np.random.Generator, keep: frozenset[str]) -> Description | None:
    """A description drawn uniformly among those whose rivals include none of `keep` (other named objects)."""
    options = [d for d in descriptions(category, catalogue) if not d.rivals & keep]
    return options[int(rng.integers(len(options)))] if options else None
