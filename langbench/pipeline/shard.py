"""Make one shard's episodes from (seed, split, index) alone: a pure function of its job, no filesystem.

`make_shard` runs unchanged in a local process or a Ray task; whoever called it writes what it returns.
The world, the resolved split and its instruction schedule are built once per process and kept here.
"""

from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from langbench.episodes import Episode
from langbench.episodes.names import episode_id, shard_file_name
from langbench.episodes.shards import encode_shard
from langbench.errors import LangbenchError, Rejection
from langbench.pipeline.factory import SplitPlan, World, draft_episode, finish_episode
from langbench.pipeline.schedule import InstructionSchedule
from langbench.pipeline.seeds import attempt_seed, seed_record
from langbench.episodes.splits import SplitSpec
from langbench.scenes.settling import AT_REST, settle_scenes

ATTEMPTS_PER_EPISODE = 50  # bound on candidates per episode before a shard gives up
ROUND = 64  # candidates drafted, then settled together, per round (the output does not depend on it)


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
        return shard_file_name(self.spec.name, self.index)


@dataclass(frozen=True)
class ShardOutput:
    """A built shard: its encoded bytes, and what building it rejected, simulated and took."""

    data: bytes
    episodes: int
    rejections: dict[str, int]
    seconds: float
    settling: dict[str, int] = field(default_factory=dict)


_WORLD: World | None = None
_PLANS: dict[tuple[SplitSpec, int], SplitPlan] = {}
_SCHEDULES: dict[tuple[SplitSpec, int, int], InstructionSchedule] = {}


def process_world() -> World:
    """The per-process world, loaded on first use in each worker."""
    global _WORLD
    if _WORLD is None:
        _WORLD = World.load()
    return _WORLD


def split_plan(spec: SplitSpec, seed: int) -> SplitPlan:
    """The per-process resolved split (its instruction space is costly to build, so it is kept)."""
    if (spec, seed) not in _PLANS:
        _PLANS[(spec, seed)] = SplitPlan.resolve(spec, process_world(), seed)
    return _PLANS[(spec, seed)]


def split_schedule(spec: SplitSpec, seed: int, total: int) -> InstructionSchedule:
    """The per-process instruction schedule of a split run of `total` episodes."""
    key = (spec, seed, total)
    if key not in _SCHEDULES:
        _SCHEDULES[key] = split_plan(spec, seed).schedule(total)
    return _SCHEDULES[key]


def make_shard(job: ShardJob) -> ShardOutput:
    """Fill the shard's slots in rounds: draft a candidate for each empty slot, settle the round's scenes
    together, then plan each; a rejected slot tries again next round. Try k of slot i always uses the same seed."""
    started = time.perf_counter()
    world = process_world()
    plan = split_plan(job.spec, job.seed)
    schedule = split_schedule(job.spec, job.seed, job.split_episodes)
    physics = world.physics(job.mesh_dir)
    rejections: Counter[str] = Counter()
    settling: Counter[str] = Counter()
    episodes: dict[int, Episode] = {}
    tries = [0] * job.episodes

    def rejected(rejection: Rejection) -> None:
        rejections[rejection.reason.value] += 1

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
                episodes[slot] = finish_episode(plan, world, draft, scene, episode_id(job.spec.name, job.index, slot), seed_record(sequence))
            except Rejection as rejection:
                rejected(rejection)
    ordered = [episodes[slot] for slot in range(job.episodes)]
    return ShardOutput(encode_shard(ordered), len(ordered), dict(sorted(rejections.items())), round(time.perf_counter() - started, 3),
                       dict(sorted(settling.items())))
