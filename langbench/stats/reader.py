"""Read shard lines as plain dicts, skipping schema validation: the fast path stats streams through.

`langbench validate` does the full pydantic check; stats only needs a few fields per episode, and
parsing them into models costs more than everything stats computes (see bench/stats.py).
"""

from __future__ import annotations

import gzip
import zlib
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import orjson

from langbench.episodes import read_shard
from langbench.errors import ShardError


@dataclass(frozen=True, slots=True)
class EpisodeFacts:
    """The fields of one episode that statistics read."""

    instruction: str
    plan_length: int
    object_receptacles: list[str]
    binding_values: list[str]


def _facts(record: dict[str, Any]) -> EpisodeFacts:
    return EpisodeFacts(
        record["instruction"], len(record["plan"]),
        [obj["receptacle"] for obj in record["objects"]], list(record["binding"].values()),
    )


def fast_facts(path: Path) -> Iterator[EpisodeFacts]:
    """One decompression of the whole shard (memory bounded by the shard size), then orjson per line."""
    try:
        data = gzip.decompress(path.read_bytes())
    except FileNotFoundError:
        raise ShardError("shard file not found", path) from None
    except (OSError, EOFError, zlib.error) as exc:
        raise ShardError(f"corrupt gzip data ({exc})", path) from None
    for number, line in enumerate(data.splitlines(), start=1):
        try:
            yield _facts(orjson.loads(line))
        except orjson.JSONDecodeError as exc:
            raise ShardError(f"not valid JSON ({exc})", f"{path}:{number}") from None
        except (KeyError, TypeError, AttributeError) as exc:
            raise ShardError(f"missing or malformed field ({type(exc).__name__}: {exc})", f"{path}:{number}") from None


def validated_facts(path: Path) -> Iterator[EpisodeFacts]:
    """The same facts through the pydantic Episode model: the baseline bench/stats.py measures against."""
    for episode in read_shard(path):
        yield EpisodeFacts(
            episode.instruction, len(episode.plan),
            [obj.receptacle for obj in episode.objects], list(episode.binding.values()),
        )
