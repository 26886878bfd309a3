"""Generate a split as fixed-size shards: each shard from (seed, split, index) alone, resumable, locked.

`make_shard` is a pure function of its job (no filesystem), so it runs unchanged in a local
process or a Ray task; the driver writes what it returns. A shard is complete when its file and
its `.done` record both exist and agree (sha256); an interrupted run leaves at most temporary
files and stale records, and the next run rebuilds exactly the shards that are not complete.
"""

from __future__ import annotations

import hashlib
import math
import os
import time
from collections import Counter
from collections.abc import Callable, Iterator
from contextlib import closing, contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydantic import BaseModel

from langbench import __version__
from langbench.episodes import Episode, Manifest, ShardInfo, SplitMix, write_manifest
from langbench.episodes.shards import atomic_write, encode_shard, sha256_file
from langbench.errors import LangbenchError, Rejection
from langbench.pipeline.executors import ExecutorKind, check_reachable, run_jobs
from langbench.pipeline.factory import SplitPlan, World, draft_episode, finish_episode
from langbench.pipeline.schedule import InstructionSchedule
from langbench.pipeline.seeds import MAX_SEED, attempt_seed, seed_record
from langbench.pipeline.splits import SplitSpec
from langbench.domain import action_space_names
from langbench.scenes.geometry import meshes_digest
from langbench.scenes.settling import AT_REST, settle_scenes

DEFAULT_SHARD_SIZE = 500
MAX_SHARD_SIZE = 10_000  # a shard's episodes are held in memory while it is built (about 65 KB each)
MAX_SHARDS = 100_000  # shard files are numbered with five digits
ATTEMPTS_PER_EPISODE = 50  # bound on candidates per episode before a shard gives up
ROUND = 64  # candidates drafted, then settled together, per round (the output does not depend on it)
LOCK = ".langbench.lock"
SETTINGS = ".langbench-run.json"


@dataclass(frozen=True)
class ShardJob:
    """Everything one shard depends on; the episodes it holds are a function of this alone."""

    spec: SplitSpec
    seed: int
    index: int
    episodes: int
    first_episode: int  # the split-wide number of the shard's first episode
    split_episodes: int  # episodes in the whole split run (fixes the instruction schedule)
    mesh_dir: str | None = None  # real meshes replacing the primitive object shapes

    @property
    def file_name(self) -> str:
        return f"{self.spec.name}-{self.index:05d}.jsonl.gz"


@dataclass(frozen=True)
class ShardOutput:
    data: bytes
    episodes: int
    rejections: dict[str, int]
    seconds: float
    settling: dict[str, int] = field(default_factory=dict)


class ShardRecord(BaseModel):
    """What building one shard produced, kept beside it so a resumed run can trust it."""

    info: ShardInfo
    rejections: dict[str, int]
    seconds: float
    settling: dict[str, int] = {}


_WORLD: World | None = None


def _world() -> World:
    """The per-process world, loaded on first use in each worker."""
    global _WORLD
    if _WORLD is None:
        _WORLD = World.load()
    return _WORLD


_PLANS: dict[tuple[SplitSpec, int], SplitPlan] = {}
_SCHEDULES: dict[tuple[SplitSpec, int, int], InstructionSchedule] = {}


def _plan(spec: SplitSpec, seed: int) -> SplitPlan:
    """The per-process resolved split (its instruction space is costly to build, so it is kept)."""
    if (spec, seed) not in _PLANS:
        _PLANS[(spec, seed)] = SplitPlan.resolve(spec, _world(), seed)
    return _PLANS[(spec, seed)]


def _schedule(spec: SplitSpec, seed: int, total: int) -> InstructionSchedule:
    key = (spec, seed, total)
    if key not in _SCHEDULES:
        _SCHEDULES[key] = _plan(spec, seed).schedule(total)
    return _SCHEDULES[key]


def make_shard(job: ShardJob) -> ShardOutput:
    """Fill the shard's slots in rounds: draft a candidate for each empty slot, settle the round's scenes
    together, then plan each; a rejected slot tries again next round. Try k of slot i always uses the same seed."""
    started = time.perf_counter()
    world = _world()
    plan = _plan(job.spec, job.seed)
    schedule = _schedule(job.spec, job.seed, job.split_episodes)
    physics = world.physics(job.mesh_dir)
    rejections: Counter[str] = Counter()
    settling: Counter[str] = Counter()
    episodes: dict[int, Episode] = {}
    tries = [0] * job.episodes

    def rejected(rejection: Rejection) -> None:
        rejections[getattr(rejection.reason, "value", str(rejection.reason))] += 1

    while len(episodes) < job.episodes:
        drafts = []
        for slot in [slot for slot in range(job.episodes) if slot not in episodes][:ROUND]:
            family, phrasing_index, binding = schedule.choice(job.first_episode + slot)
            choice = (plan.templates[family], phrasing_index, binding)
            if tries[slot] >= ATTEMPTS_PER_EPISODE:
                top = ", ".join(f"{k}={v}" for k, v in rejections.most_common(3))
                what = f" ({choice[0].family} with {binding})" if binding else f" ({choice[0].family})"
                raise LangbenchError(f"split {job.spec.name!r} shard {job.index}: episode {slot}{what} rejected {tries[slot]} times ({top})")
            sequence = attempt_seed(job.seed, job.spec.name, job.index, slot, tries[slot])
            tries[slot] += 1
            try:
                drafts.append((slot, sequence, draft_episode(plan, world, np.random.default_rng(sequence), choice, job.mesh_dir)))
            except Rejection as rejection:
                rejected(rejection)
        settlements = settle_scenes(world.catalogue, [(draft.house, draft.proposals) for _, _, draft in drafts], physics)
        for (slot, sequence, draft), settlement in zip(drafts, settlements):
            settling[AT_REST if settlement.simulated is None else settlement.simulated.value] += 1
            scene = settlement.outcome
            try:
                if isinstance(scene, Rejection):
                    raise scene
                episode_id = f"{job.spec.name}-{job.index:05d}-{slot:05d}"
                episodes[slot] = finish_episode(plan, world, draft, scene, episode_id, seed_record(sequence))
            except Rejection as rejection:
                rejected(rejection)
    ordered = [episodes[slot] for slot in range(job.episodes)]
    return ShardOutput(encode_shard(ordered), len(ordered), dict(sorted(rejections.items())), round(time.perf_counter() - started, 3),
                       dict(sorted(settling.items())))


def _record_path(directory: Path, job: ShardJob) -> Path:
    return directory / f".{job.file_name}.done.json"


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


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


@contextmanager
def directory_lock(directory: Path) -> Iterator[None]:
    """One generate per directory; a lock left by a killed process (dead pid) is taken over."""
    path = directory / LOCK
    for _ in range(2):
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
            break
        except FileExistsError:
            try:
                holder = int(path.read_text().strip() or 0)
            except (OSError, ValueError):
                holder = 0
            if holder and _pid_alive(holder):
                raise LangbenchError(
                    f"another langbench generate (pid {holder}) is writing here; remove {LOCK} if it is not", directory
                ) from None
            path.unlink(missing_ok=True)
        except OSError as exc:
            raise LangbenchError(f"cannot write here ({exc.strerror})", directory) from None
    else:
        raise LangbenchError("cannot take the directory lock", path)
    try:
        try:
            os.write(fd, str(os.getpid()).encode())
        finally:
            os.close(fd)
    except OSError as exc:
        path.unlink(missing_ok=True)
        raise LangbenchError(f"cannot write here ({exc.strerror})", path) from None
    try:
        yield
    finally:
        path.unlink(missing_ok=True)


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
    count = math.ceil(episodes / shard_size)
    meshes = str(mesh_dir.resolve()) if mesh_dir else None
    return [
        ShardJob(spec, seed, index, min(shard_size, episodes - index * shard_size), index * shard_size, episodes, meshes)
        for index in range(count)
    ]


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


def claim_directory(directory: Path, settings: RunSettings) -> None:
    """Record the run's settings, or refuse a directory whose shards were made with others.

    Settings left by a run that failed before its first shard bind nothing, so they are replaced.
    """
    path = directory / SETTINGS
    if path.exists() and holds_shards(directory):
        try:
            existing = RunSettings.model_validate_json(path.read_bytes())
        except ValueError:
            raise LangbenchError(f"{SETTINGS} is corrupt; remove it to start this directory afresh", directory) from None
        if existing == settings:
            return
        changed = [name for name in RunSettings.model_fields if getattr(existing, name) != getattr(settings, name)]
        raise LangbenchError(
            f"holds shards made with other settings ({', '.join(changed)} differ); use another --out or remove it", directory
        )
    atomic_write(path, settings.model_dump_json(indent=2).encode())


def holds_shards(directory: Path) -> bool:
    """Whether any shard or shard record of a run is in the directory."""
    return any(directory.glob("*.jsonl.gz")) or any(directory.glob(".*.done.json"))


def prepare_split(spec: SplitSpec, seed: int, episodes: int) -> World:
    """Load the world and resolve the split and its instruction schedule in this process.

    Fails fast on a bad split before any worker starts; forked workers inherit what it built.
    """
    world = _world()
    schedule = _schedule(spec, seed, episodes)
    try:
        schedule.quotas
    except LangbenchError as exc:
        raise LangbenchError(f"split {spec.name!r}: {exc}") from None
    return world


def mix_record(spec: SplitSpec, seed: int, episodes: int) -> SplitMix:
    """What the manifest says about the split's mix: the shares asked for, and the episodes each family got."""
    schedule = _schedule(spec, seed, episodes)
    return SplitMix(
        instructions=spec.instructions.value,
        declared=schedule.declared_shares(),
        family_types={template.family: template.type for template in schedule.templates},
        scheduled={template.family: quota for template, quota in zip(schedule.templates, schedule.quotas)},
        sentences=None if schedule.sentences is None else dict(zip((t.family for t in schedule.templates), schedule.sentences)),
    )


def generate_split(
    spec: SplitSpec,
    directory: Path,
    episodes: int,
    seed: int,
    workers: int = 1,
    shard_size: int = DEFAULT_SHARD_SIZE,
    progress: Callable[[int], None] = lambda done: None,
    executor: ExecutorKind = ExecutorKind.LOCAL,
    ray_address: str | None = None,
    mesh_dir: Path | None = None,
) -> Manifest:
    """Build (or finish building) every shard of a split and write its manifest last.

    A directory keeps the settings of the run that started it; resuming with other settings
    (seed, size, version, templates, catalogue, meshes) is refused rather than mixing shards.
    """
    check_request(spec, episodes, seed, shard_size)
    if executor is ExecutorKind.RAY and ray_address:
        check_reachable(ray_address)
    started = time.perf_counter()
    world = prepare_split(spec, seed, episodes)
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise LangbenchError(f"cannot create the output directory ({exc.strerror})", directory) from None
    settings = RunSettings(
        split=spec.model_dump(mode="json"), seed=seed, episodes=episodes, shard_size=shard_size,
        langbench_version=__version__, template_digest=world.library.digest, catalogue_digest=world.catalogue_digest,
        meshes_digest=meshes_digest(mesh_dir),
    )
    with directory_lock(directory):
        claim_directory(directory, settings)
        for stale in directory.glob(".*.tmp-*"):
            stale.unlink()
        jobs = shard_jobs(spec, episodes, seed, shard_size, mesh_dir)
        records: dict[int, ShardRecord] = {}
        for job in jobs:
            record = completed_record(directory, job)
            if record is not None:
                records[job.index] = record
                progress(record.info.episodes)
        pending = [job for job in jobs if job.index not in records]
        with closing(run_jobs(make_shard, pending, executor, workers, ray_address)) as results:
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
            meshes_digest=settings.meshes_digest,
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
