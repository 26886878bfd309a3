"""Ground a template: choose entities for its placeholders, the goal they give, the objects a scene needs."""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from langbench.errors import Rejection
from langbench.logic import Expr, substitute
from langbench.templates import Template
from langbench.grounding.surface import realise
from langbench.world import Catalogue
from langbench.world.catalogue import PICKABLE, RECEPTACLE


class RejectReason(str, enum.Enum):
    """Why a grounding attempt produced no episode."""

    NO_CANDIDATES = "no_entity_fits_placeholder"


@dataclass(frozen=True, slots=True)
class ObjectRequest:
    """Instances of `category` the scene must hold, on or in `receptacle` (None: anywhere)."""

    category: str
    receptacle: str | None
    count: int = 1


@dataclass(frozen=True, slots=True)
class GroundingContext:
    """What grounding may know of the house chosen for the episode.

    `neighbours` maps each receptacle to its (left, right) neighbours as seen facing it
    (None at a corner); it comes from the house geometry (scenes/), passed in as plain data.
    """

    receptacles: tuple[str, ...]
    neighbours: Mapping[str, tuple[str | None, str | None]] = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class GroundedTask:
    """A template with every placeholder bound: the goal, the sentence and what the scene must contain."""

    family: str
    phrasing_index: int
    binding: tuple[tuple[str, str], ...]
    goal: Expr
    instruction: str
    requests: tuple[ObjectRequest, ...]
    avoid_in_clutter: frozenset[str] = frozenset()  # categories clutter must not add (named, described)
    opened: frozenset[str] = frozenset()  # containers that start open

    @property
    def named_categories(self) -> set[str]:
        return {request.category for request in self.requests}


def candidates(template: Template, name: str, catalogue: Catalogue, categories: tuple[str, ...]) -> list[str]:
    """Entities that may fill a placeholder: categories (from the allowed list) or receptacles of its type."""
    placeholder = template.placeholders[name]
    if catalogue.is_a(placeholder.type, RECEPTACLE):
        pool = [r for r in catalogue.receptacles if catalogue.is_a(catalogue.receptacle_type(r), placeholder.type)]
    elif catalogue.is_a(placeholder.type, PICKABLE):
        pool = [c for c in categories if catalogue.is_a(c, placeholder.type)]
    else:
        pool = []
    return [entity for entity in pool if entity not in placeholder.exclude]


def ground_template(
    template: Template,
    catalogue: Catalogue,
    rng: np.random.Generator,
    categories: tuple[str, ...],
    context: GroundingContext,
    phrasing_index: int | None = None,
) -> GroundedTask:
    """Bind placeholders in declaration order, each drawn uniformly from what the constraints leave.

    `categories` is the split's allowed object categories (train never sees held-out ones).
    Raises Rejection when a placeholder has no candidate left.
    """
    binding: dict[str, str] = {}
    for name in template.placeholders:
        taken = {binding[other] for pair in template.distinct if name in pair for other in pair if other in binding}
        pool = [
            entity for entity in candidates(template, name, catalogue, categories)
            if entity not in taken and (entity in context.receptacles or entity not in catalogue.receptacles)
        ]
        if not pool:
            raise Rejection(RejectReason.NO_CANDIDATES, f"{template.family}.{name}")
        binding[name] = pool[int(rng.integers(len(pool)))]
    if phrasing_index is None:
        phrasing_index = int(rng.integers(len(template.phrasings)))
    requests = []
    for start in template.starts:
        low, high = start.count
        requests.append(ObjectRequest(binding[start.object], binding[start.at], int(rng.integers(low, high + 1))))
    return GroundedTask(
        family=template.family,
        phrasing_index=phrasing_index,
        binding=tuple(binding.items()),
        goal=substitute(template.goal_tree, binding),
        instruction=realise(template.phrasings[phrasing_index], binding, catalogue),
        requests=tuple(requests),
        avoid_in_clutter=frozenset(request.category for request in requests),
    )
