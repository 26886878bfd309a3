"""Which instruction each episode of a distinct-instruction split gets, fixed before any episode is made.

Families share the split equally (water-filling: a family that cannot produce its share gives
the rest to the others), the family sequence is a seeded shuffle, and the k-th episode of a
family takes entry k of that family's seeded permutation of its distinct sentences. So every
episode has a different sentence by construction, whichever worker makes it.

The last tenth of every family's permutation is held back from train: a split disjoint from
train (New Scenes) draws only from it, so the two can never share a sentence, whatever their sizes.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from langbench.errors import LangbenchError
from langbench.templates.space import FamilySpace

HOLD_BACK = 0.1  # share of each family's sentences kept for the split disjoint from train
ORDER_KEY = zlib.crc32(b"instruction-order")
SEQUENCE_KEY = zlib.crc32(b"family-sequence")


def family_quotas(capacities: Sequence[int], total: int) -> list[int]:
    """Equal shares of `total`, each capped by its family's capacity, the excess spread over the rest."""
    quotas = [0] * len(capacities)
    open_families = [i for i, capacity in enumerate(capacities) if capacity > 0]
    remaining = total
    while remaining > 0 and open_families:
        share = max(1, remaining // len(open_families))
        for family in list(open_families):
            grant = min(share, capacities[family] - quotas[family], remaining)
            quotas[family] += grant
            remaining -= grant
            if quotas[family] == capacities[family]:
                open_families.remove(family)
            if remaining == 0:
                break
    return quotas


@dataclass(frozen=True)
class InstructionSchedule:
    """The instruction of every episode number of one split run."""

    families: tuple[FamilySpace, ...]
    seed: int
    pool: int  # identifies the families shared with other splits (same order for train and new scenes)
    total: int
    held_back: bool = False  # draw from the held-back tail (disjoint from train) instead of the head

    @staticmethod
    def hold_back(size: int) -> int:
        return math.ceil(HOLD_BACK * size) if size > 1 else 0

    @cached_property
    def capacities(self) -> list[int]:
        """Sentences each family offers this split: the held-back tail, or everything before it."""
        sizes = [len(family) for family in self.families]
        return [self.hold_back(n) if self.held_back else n - self.hold_back(n) for n in sizes]

    @cached_property
    def quotas(self) -> list[int]:
        quotas = family_quotas(self.capacities, self.total)
        if sum(quotas) < self.total:
            where = "in the part held back from train" if self.held_back else "outside the part held back for new scenes"
            raise LangbenchError(f"{self.total} distinct instructions asked for, but the families have {sum(quotas)} {where}")
        return quotas

    @cached_property
    def _sequence(self) -> tuple[np.ndarray, np.ndarray]:
        """Per episode number: its family and how many earlier episodes had that family."""
        families = np.repeat(np.arange(len(self.families)), self.quotas)
        rng = np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(SEQUENCE_KEY, self.pool, self.total)))
        families = rng.permutation(families)
        ranks = np.empty(len(families), dtype=np.int64)
        for family in range(len(self.families)):
            where = np.flatnonzero(families == family)
            ranks[where] = np.arange(len(where))
        return families, ranks

    def _order(self, family: int) -> np.ndarray:
        rng = np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(ORDER_KEY, self.pool, family)))
        return rng.permutation(len(self.families[family]))

    @cached_property
    def _orders(self) -> dict[int, np.ndarray]:
        """Each family's permutation, made on first use (a process needs only the families it meets)."""
        return {}

    def choice(self, episode_number: int) -> tuple[int, int, dict[str, str]]:
        """(family index, phrasing index, shown binding) of the split's episode `episode_number`."""
        families, ranks = self._sequence
        family, rank = int(families[episode_number]), int(ranks[episode_number])
        if family not in self._orders:
            self._orders[family] = self._order(family)
        order = self._orders[family]
        position = len(order) - 1 - rank if self.held_back else rank
        phrasing_index, binding = self.families[family][int(order[position])]
        return family, phrasing_index, binding
