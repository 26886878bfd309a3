"""Generate a split: cut it into shard jobs, run them on local processes or Ray, write the manifest last.

Each shard comes from (seed, split, index) alone (pipeline.shard), and the output directory keeps
the run's settings and a record per shard (pipeline.directory), so a run resumes where it stopped.
"""

from __future__ import annotations

import math
import time
from collections import Counter
from collections.abc import Callable
from contextlib import closing
from dataclasses import dataclass
from pathlib import Path

from langbench import __version__
from langbench.domain import action_space_names
from langbench.episodes import Manifest, SplitMix, write_manifest
from langbench.errors import LangbenchError
from langbench.pipeline.directory import (
    RunSettings, ShardRecord, claim_directory, completed_record, create_directory, directory_lock, remove_temporaries, save_shard,
)
from langbench.pipeline.executors import ExecutorKind, check_reachable, run_jobs
from langbench.pipeline.factory import World
from langbench.pipeline.seeds import MAX_SEED
from langbench.pipeline.shard import ShardJob, make_shard, process_world, split_schedule
from langbench.episodes.names import DEFAULT_SHARD_SIZE, MAX_SHARD_SIZE, MAX_SHARDS
from langbench.episodes.splits import SplitSpec
from langbench.scenes.geometry import meshes_digest


@dataclass(frozen=True)
class GenerateSettings:
    """One split run as asked for: what its shards depend on (split, size, seed, meshes) and how it runs (workers, executor)."""

    spec: SplitSpec
    episodes: int
    seed: int
    shard_size: int = DEFAULT_SHARD_SIZE
    mesh_dir: Path | None = None  # real meshes replacing the primitive object shapes
    workers: int = 1
    executor: ExecutorKind = ExecutorKind.LOCAL
    ray_address: str | None = None  # a running Ray cluster; None starts a local one


def check_request(spec: SplitSpec, episodes: int, seed: int, shard_size: int) -> None:
    """Refuse what cannot be made before anything is allocated or written: the shard count and size are bounded."""
    if not 0 <= seed <= MAX_SEED:
        raise LangbenchError(f"--seed: must be between 0 and {MAX_SEED} (2**64-1), got {seed}")
    if not 1 <= shard_size <= MAX_SHARD_SIZE:
        raise LangbenchError(f"--shard-size: must be between 1 and {MAX_SHARD_SIZE:,} (a shard is built in memory), got {shard_size}")
    shards = math.ceil(episodes / shard_size) if episodes > 0 else 0
    if not 1 <= shards <= MAX_SHARDS:
        raise LangbenchError(f"split {spec.name!r}: {episodes:,} episodes need {shards:,} shards of {shard_size}; a split "
                             f"holds at least 1 and at most {MAX_SHARDS:,} shards ({MAX_SHARDS * shard_size:,} episodes "
                             "at this --shard-size)")


def shard_jobs(spec: SplitSpec, episodes: int, seed: int, shard_size: int, mesh_dir: Path | None = None) -> list[ShardJob]:
    """The split run cut into shards of `shard_size` episodes (the last one holds the rest)."""
    count = math.ceil(episodes / shard_size)
    meshes = str(mesh_dir.resolve()) if mesh_dir else None
    return [
        ShardJob(spec, seed, index, min(shard_size, episodes - index * shard_size), index * shard_size, episodes, meshes)
        for index in range(count)
    ]


def prepare_split(spec: SplitSpec, seed: int, episodes: int) -> World:
    """Load the world and resolve the split and its instruction schedule in this process.

    Fails fast on a bad split before any worker starts; forked workers inherit what it built.
    """
    world = process_world()
    schedule = split_schedule(spec, seed, episodes)
    try:
        schedule.quotas
    except LangbenchError as exc:
        raise LangbenchError(f"split {spec.name!r}: {exc}") from None
    return world


def mix_record(spec: SplitSpec, seed: int, episodes: int) -> SplitMix:
    """What the manifest says about the split's mix: the shares asked for, and the episodes each family got."""
    schedule = split_schedule(spec, seed, episodes)
    return SplitMix(
        instructions=spec.instructions.value,
        declared=schedule.declared_shares(),
        family_types={template.family: template.type for template in schedule.templates},
        scheduled={template.family: quota for template, quota in zip(schedule.templates, schedule.quotas)},
        sentences=None if schedule.sentences is None else dict(zip((t.family for t in schedule.templates), schedule.sentences)),
    )


def generate_split(settings: GenerateSettings, directory: Path, progress: Callable[[int], None] = lambda done: None) -> Manifest:
    """Build (or finish building) every shard of a split in `directory` and write its manifest last.

    A directory keeps the settings of the run that started it; resuming with other settings
    (seed, size, version, templates, catalogue, meshes) is refused rather than mixing shards.
    `progress` is called with the number of episodes each finished (or already complete) shard holds.
    """
    spec, episodes, seed, shard_size = settings.spec, settings.episodes, settings.seed, settings.shard_size
    check_request(spec, episodes, seed, shard_size)
    if settings.executor is ExecutorKind.RAY and settings.ray_address:
        check_reachable(settings.ray_address)
    started = time.perf_counter()
    world = prepare_split(spec, seed, episodes)
    create_directory(directory)
    recorded = RunSettings(
        split=spec.model_dump(mode="json"), seed=seed, episodes=episodes, shard_size=shard_size,
        langbench_version=__version__, template_digest=world.library.digest, catalogue_digest=world.catalogue_digest,
        meshes_digest=meshes_digest(settings.mesh_dir),
    )
    with directory_lock(directory):
        claim_directory(directory, recorded)
        remove_temporaries(directory)
        jobs = shard_jobs(spec, episodes, seed, shard_size, settings.mesh_dir)
        records: dict[int, ShardRecord] = {}
        for job in jobs:
            record = completed_record(directory, job)
            if record is not None:
                records[job.index] = record
                progress(record.info.episodes)
        pending = [job for job in jobs if job.index not in records]
        with closing(run_jobs(make_shard, pending, settings.executor, settings.workers, settings.ray_address)) as results:
            for job, output in results:
                records[job.index] = save_shard(directory, job, output)
                progress(output.episodes)
        rejections: Counter[str] = Counter()
        settling: Counter[str] = Counter()
        for record in records.values():
            rejections.update(record.rejections)
            settling.update(record.settling)
        manifest = Manifest(
            langbench_version=__version__,
            split=spec.name,
            seed=seed,
            episodes=episodes,
            shard_size=shard_size,
            shards=[records[job.index].info for job in jobs],
            template_digest=world.library.digest,
            catalogue_digest=world.catalogue_digest,
            meshes_digest=recorded.meshes_digest,
            action_space=action_space_names(world.catalogue),
            rejections=dict(sorted(rejections.items())),
            mix=mix_record(spec, seed, episodes),
            settling=dict(sorted(settling.items())),
            timings={
                "wall_seconds": round(time.perf_counter() - started, 3),
                "shard_seconds_total": round(sum(r.seconds for r in records.values()), 3),
            },
        )
        write_manifest(directory, manifest)
    return manifest
