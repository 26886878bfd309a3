"""Seeds that depend only on (seed, split, shard, slot, try): never on Python's randomised hash()."""

from __future__ import annotations

import zlib

import numpy as np

MAX_SEED = 2**64 - 1  # episodes store their seed record as JSON integers, which orjson keeps to 64 bits


def split_key(split: str) -> int:
    """A stable 32-bit number for a split name (CRC-32 of its UTF-8 bytes)."""
    return zlib.crc32(split.encode("utf-8"))


def attempt_seed(seed: int, split: str, shard: int, slot: int, attempt: int) -> np.random.SeedSequence:
    """The seed of try `attempt` at the episode in position `slot` of a shard."""
    return np.random.SeedSequence(entropy=seed, spawn_key=(split_key(split), shard, slot, attempt))


def seed_record(sequence: np.random.SeedSequence) -> list[int]:
    """What an episode stores to be re-drawn exactly: entropy followed by the spawn key."""
    return [int(sequence.entropy), *map(int, sequence.spawn_key)]
