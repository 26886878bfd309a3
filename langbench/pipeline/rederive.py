"""Make a stored episode again from its seed record alone: how a benchmark's integrity is proven, not trusted.

An episode is a pure function of (seed record, version, templates, catalogue, split definition):
its seed record names the SeedSequence it was drawn from (entropy, split key, shard, slot, try),
its shard and slot fix its place in the instruction schedule, and a scene settles (or is accepted at rest) to the
same floats alone or beside others. So drafting, settling and planning that one candidate again
gives the same episode, byte for byte, as the shard that holds it.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from langbench.episodes import Episode, Manifest
from langbench.episodes.names import episode_id
from langbench.errors import LangbenchError, Rejection, RejectionReason
from langbench.pipeline.directory import RUN_SETTINGS_FILE
from langbench.pipeline.factory import draft_episode, finish_episode
from langbench.pipeline.shard import process_world, split_plan, split_schedule
from langbench.episodes.splits import SplitSpec, load_splits
from langbench.scenes.settling import settle_scenes


def split_spec(directory: Path, manifest: Manifest) -> SplitSpec:
    """The split definition a directory was generated with: its run settings, else the packaged splits file."""
    settings = directory / RUN_SETTINGS_FILE
    if settings.is_file():
        try:
            return SplitSpec.model_validate(json.loads(settings.read_bytes())["split"])
        except (ValueError, KeyError, TypeError):
            raise LangbenchError("not valid run settings: cannot tell how the split was defined", settings) from None
    splits = load_splits()
    if manifest.split not in splits:
        raise LangbenchError(f"--rederive: no {RUN_SETTINGS_FILE} here and split {manifest.split!r} is not in the packaged "
                             "splits file, so its definition is unknown", directory)
    return splits[manifest.split]


def rederive_episode(spec: SplitSpec, manifest: Manifest, seed: list[int], mesh_dir: Path | None = None) -> Episode | Rejection:
    """The episode that seed record `seed` of a split run gives, or the Rejection it meets instead."""
    if len(seed) != 5:
        return Rejection(RejectionReason.BAD_SEED_RECORD, f"{seed} is not [entropy, split key, shard, slot, try]")
    entropy, key, shard, slot, attempt = seed
    world = process_world()
    plan = split_plan(spec, manifest.seed)
    schedule = split_schedule(spec, manifest.seed, manifest.episodes)
    if not 0 <= shard * manifest.shard_size + slot < manifest.episodes:
        return Rejection(RejectionReason.BAD_SEED_RECORD, f"shard {shard} slot {slot} lies outside the split's {manifest.episodes} episodes")
    family, phrasing_index, binding = schedule.choice(shard * manifest.shard_size + slot)
    choice = (plan.templates[family], phrasing_index, binding)
    meshes = str(mesh_dir.resolve()) if mesh_dir else None
    try:
        sequence = np.random.SeedSequence(entropy=entropy, spawn_key=(key, shard, slot, attempt))
    except (ValueError, TypeError) as exc:
        return Rejection(RejectionReason.BAD_SEED_RECORD, f"{seed} is not a seed ({exc})")
    try:
        draft = draft_episode(plan, world, np.random.default_rng(sequence), choice, meshes)
        (settlement,) = settle_scenes(world.catalogue, [(draft.house, draft.proposals)], world.physics(meshes))
        scene = settlement.outcome
        if isinstance(scene, Rejection):
            return scene
        return finish_episode(plan, world, draft, scene, episode_id(spec.name, shard, slot), seed)
    except Rejection as rejection:
        return rejection
