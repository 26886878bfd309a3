"""Which sentences of a family are held back from train, chosen by their words alone.

A sentence's digest is a 64-bit hash of its words: the phrasing's literal text (its pattern key)
and, slot by slot, the words the slot's entity is written with, mixed with the salt of
data/splits.yaml. Two entries of an instruction space are the same sentence exactly when they
share the pattern and the slot words (grounding/space.py), so the digest is a function of the
sentence text. A family's held-back part is the tenth (rounded up) of its sentences with the
smallest digests: the same for every seed and every number of episodes, so no seed's train split
holds another seed's New Scenes sentences.
"""

from __future__ import annotations

import hashlib
import math

import numpy as np

from langbench.grounding.space import FamilySpace, pattern_key
from langbench.grounding.surface import noun_forms
from langbench.world import Catalogue

HOLD_BACK = 0.1  # share of each family's sentences kept for the split disjoint from train
_GOLDEN = np.uint64(0x9E3779B97F4A7C15)


def hold_back_count(size: int) -> int:
    """How many of a family's `size` sentences are held back (none of a family with one sentence)."""
    return math.ceil(HOLD_BACK * size) if size > 1 else 0


def words_hash(salt: str, words: str) -> int:
    """A 64-bit hash of some words under the salt (blake2b, so the same on every platform and run)."""
    return int.from_bytes(hashlib.blake2b(f"{salt}\0{words}".encode(), digest_size=8).digest(), "little")


def _mix(values: np.ndarray) -> np.ndarray:
    """The splitmix64 finaliser, element-wise: spreads every input bit over the output."""
    values = values ^ (values >> np.uint64(30))
    values = values * np.uint64(0xBF58476D1CE4E5B9)
    values = values ^ (values >> np.uint64(27))
    values = values * np.uint64(0x94D049BB133111EB)
    return values ^ (values >> np.uint64(31))


def sentence_digests(space: FamilySpace, catalogue: Catalogue, salt: str) -> np.ndarray:
    """The digest of every sentence of a family's space, by index (uint64)."""
    template = space.template
    column = {name: i for i, name in enumerate(template.shown)}
    tables: dict[str | None, np.ndarray] = {}  # per slot form: the hash of each entity's words in that form
    digests = np.empty(len(space), dtype=np.uint64)
    for phrasing_index, phrasing in enumerate(template.phrasings):
        rows = space.rows[space.kept[phrasing_index]]
        digest = np.full(len(rows), words_hash(salt, pattern_key(phrasing)), dtype=np.uint64)
        for name, form in template.slots(phrasing_index):
            if form not in tables:
                tables[form] = np.array([words_hash(salt, noun_forms(entity, catalogue)[form]) for entity in space.entities], dtype=np.uint64)
            digest = _mix(digest * _GOLDEN + tables[form][rows[:, column[name]]])
        start, end = int(space.offsets[phrasing_index]), int(space.offsets[phrasing_index + 1])
        digests[start:end] = digest
    return digests


def held_back(space: FamilySpace, catalogue: Catalogue, salt: str) -> np.ndarray:
    """The indices (ascending) of the family's held-back sentences: those with the smallest digests (ties by index)."""
    count = hold_back_count(len(space))
    if count == 0:
        return np.zeros(0, dtype=np.int64)
    digests = sentence_digests(space, catalogue, salt)
    threshold = np.partition(digests, count - 1)[count - 1]
    below = np.flatnonzero(digests < threshold)
    tied = np.flatnonzero(digests == threshold)[: count - len(below)]
    return np.sort(np.concatenate([below, tied])).astype(np.int64)
