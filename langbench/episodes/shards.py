"""Gzip JSON-lines shards and the manifest: deterministic bytes, atomic writes, errors that name the file."""

from __future__ import annotations

import gzip
import hashlib
import io
import zlib
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

import orjson
from isal import igzip, isal_zlib
from pydantic import ValidationError

from langbench.episodes.names import MANIFEST
from langbench.episodes.schema import Episode, Manifest, ShardInfo
from langbench.errors import LangbenchError, ShardError
from langbench.files import atomic_write, open_regular, read_regular

MAX_LINE_BYTES = 1 << 20  # one episode line; generated ones are under 10 KB
MAX_MANIFEST_BYTES = 64 << 20  # a manifest lists a few hundred shards in a few KB each


def episode_line(episode: Episode) -> bytes:
    """The line a shard stores for an episode: its JSON with sorted keys (what --rederive compares byte for byte)."""
    return orjson.dumps(episode.model_dump(mode="json"), option=orjson.OPT_SORT_KEYS)


def encode_shard(episodes: Iterable[Episode]) -> bytes:
    """Gzip of one sorted-key JSON object per line; no timestamp or name, so bytes depend on content only."""
    buffer = io.BytesIO()
    with gzip.GzipFile(filename="", mode="wb", fileobj=buffer, mtime=0, compresslevel=6) as stream:
        for episode in episodes:
            stream.write(episode_line(episode) + b"\n")
    return buffer.getvalue()


def write_shard(path: Path, episodes: list[Episode]) -> ShardInfo:
    data = encode_shard(episodes)
    atomic_write(path, data)
    return ShardInfo(file=path.name, episodes=len(episodes), sha256=hashlib.sha256(data).hexdigest(), bytes=len(data))


def sha256_file(path: Path) -> str:
    """The sha256 of a regular file (a FIFO or device is refused, so hashing ends)."""
    digest = hashlib.sha256()
    with open_regular(path) as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def verified_bytes(path: Path, expected: ShardInfo) -> bytes:
    """The shard's bytes if their sha256 and size are the manifest's; else ShardError naming the shard.

    Hashing costs a fraction of the decompression every reader does anyway, so readers check by default.
    """
    try:
        data = read_regular(path, expected.bytes)
    except FileNotFoundError:
        raise ShardError("shard file not found (listed in manifest.json)", path) from None
    except OSError as exc:
        raise ShardError(f"cannot read the shard ({exc.strerror})", path) from None
    except LangbenchError as exc:
        raise ShardError(f"{exc.message.removesuffix(': not a file this reader expects')} (manifest.json lists "
                         f"{expected.bytes:,}): the shard is damaged or was replaced", path) from None
    if len(data) != expected.bytes or hashlib.sha256(data).hexdigest() != expected.sha256:
        raise ShardError("sha256 differs from manifest.json: the shard is damaged or was edited"
                         " (--no-verify reads it anyway)", path)
    return data


def check_episode_count(path: Path, found: int, expected: ShardInfo) -> None:
    """ShardError naming the shard when it holds another number of episodes than the manifest lists."""
    if found != expected.episodes:
        raise ShardError(f"holds {found} episodes but manifest.json lists {expected.episodes}"
                         " (--no-verify reads it anyway)", path)


def check_manifest_total(directory: Path, manifest: Manifest) -> None:
    """ShardError when the manifest's episode total is not the sum of its shards' counts."""
    listed = sum(shard.episodes for shard in manifest.shards)
    if listed != manifest.episodes:
        raise ShardError(f"episodes says {manifest.episodes} but its shards list {listed} "
                         "(--no-verify reads it anyway)", directory / MANIFEST)


def shard_lines(path: Path, expected: ShardInfo | None = None, limit: int | None = None) -> Iterator[bytes]:
    """Stream the raw lines of a regular gzip shard, each at most `limit` bytes (MAX_LINE_BYTES); ShardError naming shard:line.

    With `expected` (its manifest entry) the bytes are checked first and the episode count at the end.
    Memory stays bounded by the compressed shard and one line, whatever the shard inflates to.
    """
    limit = limit or MAX_LINE_BYTES
    count = 0
    try:
        source: Any = io.BytesIO(verified_bytes(path, expected)) if expected is not None else open_regular(path)
        with source, igzip.open(source, "rb") as stream:
            while line := stream.readline(limit + 1):
                count += 1
                if len(line) > limit:
                    raise ShardError(f"a line longer than {limit:,} bytes: not an episode", f"{path}:{count}")
                yield line
    except FileNotFoundError:
        raise ShardError("shard file not found", path) from None
    except (OSError, EOFError, zlib.error, isal_zlib.error) as exc:
        raise ShardError(f"corrupt gzip data ({exc})", path) from None
    except LangbenchError as exc:
        raise ShardError(exc.message, exc.where) from None
    if expected is not None:
        check_episode_count(path, count, expected)


def read_shard(path: Path, expected: ShardInfo | None = None) -> Iterator[Episode]:
    """Stream the episodes of a shard; a corrupt or invalid line raises ShardError naming shard:line.

    With `expected` (its manifest entry) the bytes are checked first and the episode count at the end.
    """
    for number, line in enumerate(shard_lines(path, expected), start=1):
        yield parse_episode(line, f"{path}:{number}")


def parse_episode(line: bytes, where: str) -> Episode:
    """The episode one JSON line holds; ShardError at `where` (file:line) when it is not valid JSON or not an episode."""
    try:
        return Episode.model_validate(orjson.loads(line))
    except orjson.JSONDecodeError as exc:
        raise ShardError(f"not valid JSON ({exc})", where) from None
    except ValidationError as exc:
        error = exc.errors()[0]
        field = ".".join(str(part) for part in error["loc"])
        raise ShardError(f"{field}: {error['msg']}", where) from None


def write_manifest(directory: Path, manifest: Manifest) -> None:
    atomic_write(directory / MANIFEST, manifest.model_dump_json(indent=2).encode() + b"\n")


def read_manifest(directory: Path) -> Manifest:
    path = directory / MANIFEST
    try:
        return Manifest.model_validate_json(read_regular(path, MAX_MANIFEST_BYTES))
    except FileNotFoundError:
        raise ShardError("no manifest.json: not a langbench dataset directory", directory) from None
    except OSError as exc:
        raise ShardError(f"cannot read ({exc.strerror})", path) from None
    except LangbenchError as exc:
        raise ShardError(exc.message, path) from None
    except ValidationError as exc:
        error = exc.errors()[0]
        field = ".".join(str(part) for part in error["loc"])
        raise ShardError(f"{field}: {error['msg']}", path) from None


def listed_shards(directory: Path, verify: bool = True, manifest: Manifest | None = None) -> list[tuple[Path, ShardInfo | None]]:
    """Each shard a split's manifest lists, paired with the entry to check it against (None when not verifying).

    `manifest` stands in for the directory's manifest.json where another record holds it (an export's card).
    """
    manifest = manifest or read_manifest(directory)
    if verify:
        check_manifest_total(directory, manifest)
    for shard in manifest.shards:
        if Path(shard.file).name != shard.file or not shard.file:
            raise ShardError(f"shards: {shard.file!r} is not a file name inside the split directory", directory / MANIFEST)
    return [(directory / shard.file, shard if verify else None) for shard in manifest.shards]


def shard_entry(path: Path) -> ShardInfo:
    """The manifest entry of a shard file, from the manifest.json beside it; ShardError when it has none."""
    if not (path.parent / MANIFEST).is_file():
        if not path.exists():
            raise ShardError("shard file not found", path)
        raise ShardError("no manifest.json beside the shard to check it against (--no-verify reads it anyway)", path)
    for shard in read_manifest(path.parent).shards:
        if shard.file == path.name:
            return shard
    raise ShardError("shard is not listed in the manifest.json beside it (--no-verify reads it anyway)", path)
