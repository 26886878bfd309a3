"""Spatial relationships: name a receptacle by the neighbour it stands beside, from the house geometry.

`neighbours[n] = (left, right)` as seen facing n (`world.layout.wall_neighbours`), so receptacle r
is "to the left of n" when it is n's left neighbour; n has one left neighbour, which makes the
phrase unambiguous as long as n's noun names only n in the house. A phrase never holds the
receptacle's own noun: the receptacle is known only by where it stands.
"""

from __future__ import annotations

import re

import numpy as np

from langbench.grounding.house_view import GroundingContext
from langbench.world import Catalogue

KIND_NOUNS = {"surface": "surface", "container": "container"}


def position_phrases(receptacle: str, catalogue: Catalogue, context: GroundingContext) -> list[str]:
    """Every '<kind> to the left/right of the <neighbour>' that picks out `receptacle` in this house."""
    kind = KIND_NOUNS[catalogue.receptacle_type(receptacle)]
    own = re.compile(rf"\b{re.escape(catalogue.noun(receptacle).lower())}\b")
    nouns = [catalogue.noun(name).lower() for name in context.receptacles]
    phrases = []
    for neighbour in sorted(context.neighbours):
        if neighbour == receptacle or neighbour not in context.receptacles:
            continue
        left, right = context.neighbours[neighbour]
        noun = catalogue.noun(neighbour)
        if nouns.count(noun.lower()) > 1 or own.search(noun.lower()) or own.search(kind):
            continue  # the anchor must name one receptacle, and the phrase must not name the target
        if left == receptacle:
            phrases.append(f"{kind} to the left of the {noun}")
        if right == receptacle:
            phrases.append(f"{kind} to the right of the {noun}")
    return phrases


def position_phrase(receptacle: str, catalogue: Catalogue, context: GroundingContext, rng: np.random.Generator) -> str | None:
    """One of the position phrases, drawn uniformly; None when the house gives the receptacle no neighbour."""
    phrases = position_phrases(receptacle, catalogue, context)
    return phrases[int(rng.integers(len(phrases)))] if phrases else None
