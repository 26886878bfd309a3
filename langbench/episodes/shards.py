"""Gzip JSON-lines shards and the manifest: deterministic bytes, atomic writes, errors that name the file."""

from __future__ import annotations

import gzip
import hashlib
import io
import os
import zlib
from collections.abc import Iterable, Iterator
from pathlib import Path

import orjson
from pydantic import ValidationError

from langbench.episodes.schema import Episode, Manifest, ShardInfo
from langbench.errors import ShardError

MANIFEST = "manifest.json"


def atomic_write(path: Path, data: bytes) -> None:
    """Write to a temporary sibling, flush to disk, then rename: readers never see half a file."""
    temporary = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    with open(temporary, "wb") as handle:
        handle.write(data)
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(temporary, path)


def encode_shard(episodes: Iterable[Episode]) -> bytes:
    """Gzip of one sorted-key JSON object per line; no timestamp or name, so bytes depend on content only."""
    buffer = io.BytesIO()
    with gzip.GzipFile(filename="", mode="wb", fileobj=buffer, mtime=0, compresslevel=6) as stream:
        for episode in episodes:
            stream.write(orjson.dumps(episode.model_dump(mode="json"), option=orjson.OPT_SORT_KEYS) + b"\n")
    return buffer.getvalue()


def write_shard(path: Path, episodes: list[Episode]) -> ShardInfo:
    data = encode_shard(episodes)
    atomic_write(path, data)
    return ShardInfo(file=path.name, episodes=len(episodes), sha256=hashlib.sha256(data).hexdigest(), bytes=len(data))


def sha256_file(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def read_shard(path: Path) -> Iterator[Episode]:
    """Stream the episodes of a shard; a corrupt or invalid line raises ShardError naming shard:line."""
    try:
        with gzip.open(path, "rb") as stream:
            for number, line in enumerate(stream, start=1):
                try:
                    yield Episode.model_validate(orjson.loads(line))
                except orjson.JSONDecodeError as exc:
                    raise ShardError(f"not valid JSON ({exc})", f"{path}:{number}") from None
                except ValidationError as exc:
                    error = exc.errors()[0]
                    field = ".".join(str(part) for part in error["loc"])
                    raise ShardError(f"{field}: {error['msg']}", f"{path}:{number}") from None
    except FileNotFoundError:
        raise ShardError("shard file not found", path) from None
    except (OSError, EOFError, zlib.error) as exc:
        raise ShardError(f"corrupt gzip data ({exc})", path) from None


def write_manifest(directory: Path, manifest: Manifest) -> None:
    atomic_write(directory / MANIFEST, manifest.model_dump_json(indent=2).encode() + b"\n")


def read_manifest(directory: Path) -> Manifest:
    path = directory / MANIFEST
    try:
        return Manifest.model_validate_json(path.read_bytes())
    except FileNotFoundError:
        raise ShardError("no manifest.json: not a langbench dataset directory", directory) from None
    except ValidationError as exc:
        error = exc.errors()[0]
        field = ".".join(str(part) for part in error["loc"])
        raise ShardError(f"{field}: {error['msg']}", path) from None
