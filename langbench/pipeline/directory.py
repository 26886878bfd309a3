"""A split's output directory as a protocol: one writer (a lock), the run's settings, a record beside each shard.

A shard is complete when its file and its `.done.json` record both exist and agree (sha256); an
interrupted run leaves at most temporary files and stale records, and the next run rebuilds exactly
the shards that are not complete. Every write is a temporary file renamed into place.
"""

from __future__ import annotations

import hashlib
from contextlib import AbstractContextManager
from pathlib import Path

from pydantic import BaseModel

from langbench.episodes import ShardInfo
from langbench.episodes.discovery import holds_shards
from langbench.episodes.names import SHARD_RECORD_SUFFIX
from langbench.episodes.shards import sha256_file
from langbench.files import atomic_write, writer_lock
from langbench.errors import LangbenchError
from langbench.pipeline.shard import ShardJob, ShardOutput

LOCK = ".langbench.lock"
RUN_SETTINGS_FILE = ".langbench-run.json"


class ShardRecord(BaseModel):
    """What building one shard produced, kept beside it so a resumed run can trust it."""

    info: ShardInfo
    rejections: dict[str, int]
    seconds: float
    settling: dict[str, int] = {}


class RunSettings(BaseModel):
    """Everything a directory's shards depend on; a resumed run must match it exactly."""

    split: dict[str, object]
    seed: int
    episodes: int
    shard_size: int
    langbench_version: str
    template_digest: str
    catalogue_digest: str
    meshes_digest: str | None


def create_directory(directory: Path) -> None:
    """Make the output directory (and its parents), or say in one line why it cannot be made."""
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise LangbenchError(f"cannot create the output directory ({exc.strerror})", directory) from None


def _record_path(directory: Path, job: ShardJob) -> Path:
    return directory / f".{job.file_name}{SHARD_RECORD_SUFFIX}"


def save_shard(directory: Path, job: ShardJob, output: ShardOutput) -> ShardRecord:
    """Write the shard, then its record: a record never exists without the whole shard before it."""
    path = directory / job.file_name
    atomic_write(path, output.data)
    info = ShardInfo(file=job.file_name, episodes=output.episodes, sha256=hashlib.sha256(output.data).hexdigest(), bytes=len(output.data))
    record = ShardRecord(info=info, rejections=output.rejections, seconds=output.seconds, settling=output.settling)
    atomic_write(_record_path(directory, job), record.model_dump_json().encode())
    return record


def completed_record(directory: Path, job: ShardJob) -> ShardRecord | None:
    """The shard's record if the shard on disk is whole and matches it; None means rebuild."""
    try:
        record = ShardRecord.model_validate_json(_record_path(directory, job).read_bytes())
    except (FileNotFoundError, ValueError):
        return None
    path = directory / job.file_name
    if record.info.episodes != job.episodes or not path.exists() or sha256_file(path) != record.info.sha256:
        return None
    return record


def remove_temporaries(directory: Path) -> None:
    """Delete the temporary files an interrupted write left behind (call it holding the lock)."""
    for stale in directory.glob(".*.tmp-*"):
        stale.unlink()


def directory_lock(directory: Path) -> AbstractContextManager[None]:
    """One generate per directory (files.writer_lock, the lock `train` takes too)."""
    return writer_lock(directory / LOCK, "generate")


def claim_directory(directory: Path, settings: RunSettings) -> None:
    """Record the run's settings, or refuse a directory whose shards were made with others (or with unknown ones).

    Settings left by a run that failed before its first shard bind nothing, so they are replaced.
    """
    path = directory / RUN_SETTINGS_FILE
    if not path.exists() and holds_shards(directory):
        raise LangbenchError(f"holds shards but no {RUN_SETTINGS_FILE}, so nothing says which settings made them; "
                             "use another --out, or remove the shards to start afresh", directory)
    if path.exists() and holds_shards(directory):
        try:
            existing = RunSettings.model_validate_json(path.read_bytes())
        except ValueError:
            raise LangbenchError(f"{RUN_SETTINGS_FILE} is corrupt; remove it to start this directory afresh", directory) from None
        if existing == settings:
            return
        changed = [name for name in RunSettings.model_fields if getattr(existing, name) != getattr(settings, name)]
        raise LangbenchError(
            f"holds shards made with other settings ({', '.join(changed)} differ); use another --out or remove it", directory
        )
    atomic_write(path, settings.model_dump_json(indent=2).encode())

