"""How a split directory names its files and its episodes, and how many episodes a shard holds: written once.

A generated split `<split>/` holds `manifest.json` and shards `<split>-NNNNN.jsonl.gz`, numbered from 0;
the episode in slot S of shard N is `<split>-NNNNN-SSSSS` (`llarp-<split>-NNNNN` when imported). An export writes each shard again as
`<split>-NNNNN.parquet`. The generator, the importer, rederive and validate's provenance checks all
name things through these functions, so a name they write is a name the others expect. Every reader
holds a split name and an episode id to these forms (`SPLIT_NAME_PATTERN`, `EPISODE_ID_PATTERN`, in the episode and
trajectory schemas), because both become path parts of what evaluate and report write.
"""

from __future__ import annotations

import re

SPLIT_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")  # an identifier: a directory name, never '/', '..' or a space
# Anchored for pydantic's `pattern` (a Rust regex, which searches, and whose `$` is the end of the text):
# a split name, and an episode id as generated (<split>-NNNNN-SSSSS) or imported (llarp-<split>-NNNNN).
SPLIT_NAME_PATTERN = rf"^{SPLIT_NAME.pattern}$"
EPISODE_ID_PATTERN = rf"^(?:{SPLIT_NAME.pattern}-\d{{5}}-\d{{5}}|llarp-{SPLIT_NAME.pattern}-\d{{5,}})$"

MANIFEST = "manifest.json"
SHARD_SUFFIX = ".jsonl.gz"
PARQUET_SUFFIX = ".parquet"
SHARD_RECORD_SUFFIX = ".done.json"  # generate's record beside a finished shard: .<shard file>.done.json
EPISODE_SUFFIXES = (SHARD_SUFFIX, PARQUET_SUFFIX)  # the files that hold episodes: generated shards, exported Parquet

DEFAULT_SHARD_SIZE = 500  # episodes per shard unless --shard-size says otherwise; the importer's too
MAX_SHARD_SIZE = 10_000  # a shard's episodes are held in memory while it is built (about 65 KB each)
MAX_SHARDS = 100_000  # shard files are numbered with five digits


def shard_file_name(split: str, index: int, suffix: str = SHARD_SUFFIX) -> str:
    """The file name of shard `index` of `split` (a JSONL shard, or with PARQUET_SUFFIX its export)."""
    return f"{split}-{index:05d}{suffix}"


def episode_id(split: str, shard: int, slot: int) -> str:
    """The id of the episode in slot `slot` of shard `shard` of a generated split."""
    return f"{split}-{shard:05d}-{slot:05d}"


def imported_episode_id(split: str, index: int) -> str:
    """The id import-llarp gives the `index`-th episode of a release file it imports as `split`."""
    return f"llarp-{split}-{index:05d}"


def parquet_name(shard_file: str) -> str:
    """The name an export gives the Parquet file it makes of a JSONL shard."""
    return shard_file.removesuffix(SHARD_SUFFIX) + PARQUET_SUFFIX
