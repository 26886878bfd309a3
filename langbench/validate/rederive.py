"""The --rederive check: regenerate sampled episodes of each shard from their seed records and compare the bytes."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from langbench.episodes import Episode, Manifest
from langbench.episodes.shards import episode_line
from langbench.errors import LangbenchError, Rejection
from langbench.scenes.geometry import meshes_digest
from langbench.validate.provenance import is_imported

REDERIVE_CHECK = "rederived"
SAMPLE_KEY = 0x5EED  # the sample of slots is seeded, so the same command checks the same episodes


def sampled_slots(shard_index: int, episodes: int, sample: int | None) -> frozenset[int] | None:
    """Which slots of a shard to regenerate: None for all of them, or `sample` drawn by a seeded generator."""
    if sample is None or sample >= episodes:
        return None
    rng = np.random.default_rng(np.random.SeedSequence(SAMPLE_KEY, spawn_key=(shard_index,)))
    return frozenset(int(slot) for slot in rng.choice(episodes, size=sample, replace=False))


@dataclass
class Rederiver:
    """Regenerates episodes of one split with the definition and meshes it was generated with."""

    directory: Path
    manifest: Manifest
    mesh_dir: Path | None = None

    def __post_init__(self) -> None:
        from langbench.pipeline.rederive import split_spec

        if is_imported(self.manifest):
            raise LangbenchError("--rederive: this split was imported from the LLaRP release and keeps no seed records",
                                 self.directory)
        if self.manifest.meshes_digest != meshes_digest(self.mesh_dir):
            wanted = "the mesh directory it was generated with (--meshes)" if self.manifest.meshes_digest else "no --meshes"
            raise LangbenchError(f"--rederive: this split's meshes_digest does not match; use {wanted}",
                                 self.directory / "manifest.json")
        self.spec = split_spec(self.directory, self.manifest)

    def problem(self, episode: Episode) -> str | None:
        """None when the episode's seed record gives exactly the stored episode again."""
        from langbench.pipeline.rederive import rederive_episode

        again = rederive_episode(self.spec, self.manifest, episode.seed, self.mesh_dir)
        if isinstance(again, Rejection):
            return f"its seed record gives no episode ({again})"
        if episode_line(again) == episode_line(episode):
            return None
        stored, fresh = episode.model_dump(mode="json"), again.model_dump(mode="json")
        differ = sorted(name for name in stored if stored[name] != fresh.get(name))
        return f"differs from what its seed record gives in {', '.join(differ)}"
