"""Which family (and, where the split says so, which sentence) each episode of a split gets, fixed before any episode is made.

A split's mix weighs task types; a type's families share its weight equally, and each family gets
exactly its share of the episodes (largest remainder), in a seeded shuffle of the episode numbers.
Within a family, the k-th episode takes entry k of a seeded permutation of the family's distinct
sentences, wrapping around when the family has fewer sentences than episodes: every sentence is used
before any repeats, and repeats are spread evenly (no sentence is used twice more than another).
`distinct` splits never wrap: a family that runs out of sentences gives the rest of its share to the
others (water-filling), and the manifest records how the mix moved.

A tenth of every family's sentences, chosen by their words alone (pipeline/held_back.py), is held
back from train: a split disjoint from train (New Scenes) draws only from it, so the two never share a
sentence, whatever their sizes and whatever seed made each of them.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from langbench.errors import LangbenchError
from langbench.grounding.space import FamilySpace
from langbench.episodes.splits import InstructionPolicy
from langbench.templates import Template

MAX_EPISODES = 10_000_000  # per split run: the schedule holds a few bytes per episode
ORDER_KEY = zlib.crc32(b"instruction-order")
SEQUENCE_KEY = zlib.crc32(b"family-sequence")


def family_weights(templates: Sequence[Template], mix: dict[str, float] | None) -> list[float]:
    """Each family's weight: its type's weight shared equally among the type's families (all 1 without a mix)."""
    if mix is None:
        return [1.0] * len(templates)
    members: dict[str, int] = {}
    for template in templates:
        members[template.type] = members.get(template.type, 0) + 1
    missing = sorted(set(mix) - set(members))
    if missing:
        raise LangbenchError(f"mix names task type {missing[0]!r}, which none of the split's families has (types: {', '.join(sorted(members))})")
    return [mix.get(template.type, 0.0) / members[template.type] for template in templates]


def apportion(weights: Sequence[float], total: int) -> list[int]:
    """`total` split in proportion to `weights` by largest remainder (ties to the earlier index); sums to `total`."""
    scale = sum(weights)
    if total <= 0 or scale <= 0:
        return [0] * len(weights)
    exact = [total * w / scale for w in weights]
    counts = [math.floor(x) for x in exact]
    by_remainder = sorted(range(len(weights)), key=lambda i: (-(exact[i] - counts[i]), i))
    for i in by_remainder[: total - sum(counts)]:
        counts[i] += 1
    return counts


def family_quotas(weights: Sequence[float], capacities: Sequence[int | None], total: int) -> list[int]:
    """Shares of `total` in proportion to `weights`, each capped by its capacity (None: no cap), the excess spread over the rest."""
    quotas = [0] * len(weights)
    open_families = [i for i, (w, c) in enumerate(zip(weights, capacities)) if w > 0 and (c is None or c > 0)]
    remaining = total
    while remaining > 0 and open_families:
        shares = apportion([weights[i] for i in open_families], remaining)
        capped = [i for i, share in zip(open_families, shares) if capacities[i] is not None and share >= capacities[i]]  # type: ignore[operator]
        if not capped:
            for i, share in zip(open_families, shares):
                quotas[i] = share
            break
        for i in capped:
            quotas[i] = int(capacities[i])  # type: ignore[arg-type]
            remaining -= quotas[i]
            open_families.remove(i)
    return quotas


@dataclass(frozen=True)
class InstructionSchedule:
    """The family, and for sentence-scheduled policies the sentence, of every episode number of one split run."""

    templates: tuple[Template, ...]
    weights: tuple[float, ...]  # per family
    policy: InstructionPolicy
    seed: int
    pool: int  # identifies the families shared with other splits (same order for train and new scenes)
    total: int
    spaces: tuple[FamilySpace, ...] | None = None  # the families' distinct sentences; None for `any`
    held_back: tuple[np.ndarray, ...] | None = None  # per family, the indices of its held-back sentences (with spaces)

    def __post_init__(self) -> None:
        if self.spaces is not None and (self.held_back is None or len(self.held_back) != len(self.spaces)):
            raise ValueError("a sentence schedule needs each family's held-back sentences")

    @cached_property
    def sentences(self) -> list[int] | None:
        """Sentences each family offers this split: the held-back ones, or all the others; None for `any`."""
        if self.spaces is None or self.held_back is None:
            return None
        if self.policy is InstructionPolicy.DISJOINT_FROM_TRAIN:
            return [len(held) for held in self.held_back]
        return [len(space) - len(held) for space, held in zip(self.spaces, self.held_back)]

    @cached_property
    def quotas(self) -> list[int]:
        """Episodes per family; a LangbenchError when the families cannot supply `total` under the policy."""
        if self.total > MAX_EPISODES:
            raise LangbenchError(f"{self.total} episodes asked for; one split run makes at most {MAX_EPISODES:,}")
        sentences = self.sentences
        if sentences is None:
            capacities: list[int | None] = [None] * len(self.templates)
        elif self.policy is InstructionPolicy.DISTINCT:
            capacities = list(sentences)
        else:
            capacities = [None if n > 0 else 0 for n in sentences]
        quotas = family_quotas(self.weights, capacities, self.total)
        if sum(quotas) < self.total:
            where = "in the part held back from train" if self.policy is InstructionPolicy.DISJOINT_FROM_TRAIN else "outside the part held back for new scenes"
            what = "distinct instructions" if self.policy is InstructionPolicy.DISTINCT else "episodes"
            raise LangbenchError(f"{self.total} {what} asked for, but the weighted families have {sum(quotas)} {where}")
        return quotas

    @cached_property
    def _sequence(self) -> tuple[np.ndarray, np.ndarray]:
        """Per episode number: its family and how many earlier episodes had that family."""
        families = np.repeat(np.arange(len(self.templates), dtype=np.int32), self.quotas)
        rng = np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(SEQUENCE_KEY, self.pool, self.total)))
        families = rng.permutation(families)
        ranks = np.empty(len(families), dtype=np.int64)
        for family in range(len(self.templates)):
            where = np.flatnonzero(families == family)
            ranks[where] = np.arange(len(where))
        return families, ranks

    def _order(self, family: int) -> np.ndarray:
        """A seeded permutation of the sentences the family offers this split (held back, or not held back)."""
        assert self.spaces is not None and self.held_back is not None
        held = self.held_back[family]
        if self.policy is InstructionPolicy.DISJOINT_FROM_TRAIN:
            offered = held
        else:
            keep = np.ones(len(self.spaces[family]), dtype=bool)
            keep[held] = False
            offered = np.flatnonzero(keep)
        rng = np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(ORDER_KEY, self.pool, family)))
        return rng.permutation(offered)

    @cached_property
    def _orders(self) -> dict[int, np.ndarray]:
        """Each family's permutation, made on first use (a process needs only the families it meets)."""
        return {}

    def family_of(self, episode_number: int) -> int:
        return int(self._sequence[0][episode_number])

    def choice(self, episode_number: int) -> tuple[int, int | None, dict[str, str] | None]:
        """(family index, phrasing index, shown binding) of episode `episode_number`; phrasing and binding are None for `any`."""
        families, ranks = self._sequence
        family, rank = int(families[episode_number]), int(ranks[episode_number])
        if self.spaces is None or self.sentences is None:
            return family, None, None
        if family not in self._orders:
            self._orders[family] = self._order(family)
        order = self._orders[family]
        phrasing_index, binding = self.spaces[family][int(order[rank % len(order)])]
        return family, phrasing_index, binding

    def declared_shares(self) -> dict[str, float]:
        """Task type -> the share of episodes the split's mix asks for."""
        scale = sum(self.weights)
        shares: dict[str, float] = {}
        for template, weight in zip(self.templates, self.weights):
            shares[template.type] = shares.get(template.type, 0.0) + weight / scale
        return {kind: round(share, 6) for kind, share in shares.items()}
