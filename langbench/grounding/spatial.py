"""Spatial relationships: name a receptacle by the neighbour it stands beside, from the house geometry.

`neighbours[n] = (left, right)` as seen facing n (`world.layout.wall_neighbours`), so receptacle r
is "to the left of n" when it is n's left neighbour; n has one left neighbour, which makes the
phrase unambiguous as long as n's noun names only n in the house. A phrase never holds the
receptacle's own noun: the receptacle is known only by where it stands.

The direction word must carry the choice (issue 34): n is an anchor for r only when n's other
neighbour would fit the words as well, a receptacle of the same kind that no other placeholder
holds (not the source the object starts on). An agent that ignores "left"/"right" then finds two
candidates at the anchor and can do no better than a coin flip.
"""

from __future__ import annotations

import re
from collections.abc import Set

import numpy as np

from langbench.grounding.house_view import GroundingContext
from langbench.world import Catalogue

KIND_NOUNS = {"surface": "surface", "container": "container"}


def position_phrases(receptacle: str, catalogue: Catalogue, context: GroundingContext, taken: Set[str] = frozenset()) -> list[str]:
    """Every '<kind> to the left/right of the <neighbour>' that picks out `receptacle` in this house only by its direction.

    `taken`: receptacles other placeholders hold; the anchor's other neighbour must not be one of them.
    """
    kind = catalogue.receptacle_type(receptacle)
    word = KIND_NOUNS[kind]
    own = re.compile(rf"\b{re.escape(catalogue.noun(receptacle).lower())}\b")
    nouns = [catalogue.noun(name).lower() for name in context.receptacles]
    phrases = []
    for neighbour in sorted(context.neighbours):
        if neighbour == receptacle or neighbour not in context.receptacles:
            continue
        noun = catalogue.noun(neighbour)
        if nouns.count(noun.lower()) > 1 or own.search(noun.lower()) or own.search(word):
            continue  # the anchor must name one receptacle, and the phrase must not name the target
        for side, (here, other) in (("left", context.neighbours[neighbour]), ("right", context.neighbours[neighbour][::-1])):
            if here == receptacle and _rival(other, kind, catalogue, context, taken):
                phrases.append(f"{word} to the {side} of the {noun}")
    return phrases


def _rival(other: str | None, kind: str, catalogue: Catalogue, context: GroundingContext, taken: Set[str]) -> bool:
    """Whether the anchor's other neighbour fits the phrase too: in the house, of the same kind, held by no placeholder."""
    return other is not None and other in context.receptacles and catalogue.receptacle_type(other) == kind and other not in taken


def position_phrase(receptacle: str, catalogue: Catalogue, context: GroundingContext, rng: np.random.Generator,
                    taken: Set[str] = frozenset()) -> str | None:
    """One of the position phrases, drawn uniformly; None when no anchor makes the direction decide."""
    phrases = position_phrases(receptacle, catalogue, context, taken)
    return phrases[int(rng.integers(len(phrases)))] if phrases else None
