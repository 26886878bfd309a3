"""Ground a template: choose entities for its placeholders, the goal they give, the objects a scene needs."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from langbench.domain import ObjectRequest
from langbench.errors import Rejection, RejectionReason
from langbench.grounding.house_view import GroundingContext
from langbench.grounding.referring import describe
from langbench.grounding.spatial import position_phrase, position_phrases
from langbench.grounding.surface import Forms, realise
from langbench.logic import And, Atom, Expr, substitute
from langbench.templates import Refer, Template
from langbench.world import Catalogue
from langbench.world.catalogue import PICKABLE, RECEPTACLE

__all__ = ["GroundedTask", "GroundingContext", "candidates", "ground_template"]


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


def candidates(template: Template, name: str, catalogue: Catalogue, categories: tuple[str, ...]) -> list[str]:
    """Entities that may fill a placeholder: categories (from the allowed list) or receptacles of its type."""
    placeholder = template.placeholders[name]
    if catalogue.is_a(placeholder.type, RECEPTACLE):
        pool = [r for r in catalogue.receptacles if catalogue.is_a(catalogue.receptacle_type(r), placeholder.type)]
    elif catalogue.is_a(placeholder.type, PICKABLE):
        pool = [
            c for c in categories
            if catalogue.is_a(c, placeholder.type) and (not placeholder.heldout or catalogue.categories[c].heldout)
        ]
    else:
        pool = []
    return [entity for entity in pool if entity not in placeholder.exclude]


def partners(template: Template, name: str) -> set[str]:
    """The placeholders that must differ from `name`."""
    return {other for pair in template.distinct if name in pair for other in pair if other != name}


def bind(
    template: Template,
    catalogue: Catalogue,
    rng: np.random.Generator,
    categories: tuple[str, ...],
    context: GroundingContext,
    fixed: Mapping[str, str],
) -> dict[str, str]:
    """Fill the placeholders `fixed` leaves open, in declaration order, uniformly under the constraints.

    A receptacle named by its position comes last and only from those a direction word can pick out
    once the others are bound (`spatial.position_phrases`): its anchor's other neighbour must be free.
    """
    binding = dict(fixed)
    for name, entity in fixed.items():
        if entity in catalogue.receptacles and entity not in context.receptacles:
            raise Rejection(RejectionReason.NOT_IN_HOUSE, f"{template.family}.{name}={entity}")
    by_position = [name for name, p in template.placeholders.items() if p.refer is Refer.POSITION]
    for name in [n for n in template.placeholders if n not in by_position] + by_position:
        if name in binding:
            continue
        taken = {binding[other] for other in partners(template, name) if other in binding}
        pool = [
            entity for entity in candidates(template, name, catalogue, categories)
            if entity not in taken and (entity in context.receptacles or entity not in catalogue.receptacles)
        ]
        if name in by_position:
            held = set(binding.values())
            pool = [entity for entity in pool if position_phrases(entity, catalogue, context, held)]
            if not pool:
                raise Rejection(RejectionReason.NO_NEIGHBOUR, f"{template.family}.{name}")
        if not pool:
            raise Rejection(RejectionReason.NO_CANDIDATES, f"{template.family}.{name}")
        binding[name] = pool[int(rng.integers(len(pool)))]
    return {name: binding[name] for name in template.placeholders}


def _referring_forms(
    template: Template, binding: dict[str, str], catalogue: Catalogue, rng: np.random.Generator, context: GroundingContext
) -> tuple[dict[str, Forms], set[str]]:
    """Forms of the placeholders not named by their noun, and the categories to keep out: look-alikes, and
    categories that would serve the same situation."""
    named: dict[str, Forms] = {}
    rivals: set[str] = set()
    objects = {binding[n] for n, p in template.placeholders.items() if binding[n] in catalogue.categories}
    for name, placeholder in template.placeholders.items():
        entity = binding[name]
        if placeholder.refer is Refer.APPEARANCE:
            description = describe(entity, catalogue, rng, frozenset(objects - {entity}))
            if description is None:
                raise Rejection(RejectionReason.NO_DESCRIPTION, f"{template.family}.{name}={entity}")
            named[name] = description.forms()
            rivals |= description.rivals
        elif placeholder.refer is Refer.POSITION:
            taken = {binding[other] for other in template.placeholders if other != name}
            phrase = position_phrase(entity, catalogue, context, rng, taken)
            if phrase is None:
                raise Rejection(RejectionReason.NO_NEIGHBOUR, f"{template.family}.{name}={entity}")
            named[name] = {None: phrase}
        elif placeholder.refer is Refer.USE:
            category = catalogue.categories[entity]
            named[name] = {None: category.uses[int(rng.integers(len(category.uses)))]}
            rivals |= {other.replace(" ", "_") for other in category.shares_uses_with}
    return named, rivals


def ground_template(
    template: Template,
    catalogue: Catalogue,
    rng: np.random.Generator,
    categories: tuple[str, ...],
    context: GroundingContext,
    phrasing_index: int | None = None,
    choice: tuple[int, Mapping[str, str]] | None = None,
) -> GroundedTask:
    """Bind placeholders, each drawn uniformly from what the constraints leave, and write the sentence.

    `categories` is the split's allowed object categories (train never sees held-out ones).
    `choice` = (phrasing index, binding of some placeholders), e.g. one entry of
    `instruction_space`, fixes the sentence; the rest (hidden sources) is sampled.
    Raises Rejection when a placeholder has no candidate left or cannot be referred to in this house.
    """
    fixed: Mapping[str, str] = {}
    if choice is not None:
        phrasing_index, fixed = choice
    binding = bind(template, catalogue, rng, categories, context, fixed)
    if phrasing_index is None:
        phrasing_index = int(rng.integers(len(template.phrasings)))
    named, rivals = _referring_forms(template, binding, catalogue, rng, context)
    requests = []
    for start in template.starts:
        low, high = start.count
        requests.append(ObjectRequest(binding[start.object], binding[start.at], int(rng.integers(low, high + 1))))
    opened = set()
    for name, chance in template.start_open.items():
        container = binding.get(name, name)
        if container not in context.receptacles:
            raise Rejection(RejectionReason.NOT_IN_HOUSE, f"{template.family}.start_open={container}")
        if rng.random() < chance:
            opened.add(container)
    bound_objects = {entity for entity in binding.values() if entity in catalogue.categories}
    goal = substitute(template.goal_tree, binding)
    kept = [binding.get(name, name) for name in template.keep_as_found]
    if kept:  # the container must end as it started: no switching branches by opening or closing it
        goal = And((goal, *(Atom("opened" if c in opened else "closed", (c,)) for c in kept)))
    return GroundedTask(
        family=template.family,
        phrasing_index=phrasing_index,
        binding=tuple(binding.items()),
        goal=goal,
        instruction=realise(template.phrasings[phrasing_index], binding, catalogue, named),
        requests=tuple(requests),
        avoid_in_clutter=frozenset(bound_objects | rivals),
        opened=frozenset(opened),
    )
