"""Checks that trust nothing the manifest says: files on disk, counts, digests and each episode's seed record.

A manifest is a claim about its directory. These checks compare it with what is there: the shard
files on disk are exactly those listed, the counts add up and follow the shard size, the digests
are those of the installed templates and catalogue (and of the run settings kept beside the
shards), and every episode's split, id and seed record are the ones its place in the split gives.
"""

from __future__ import annotations

import functools
import hashlib
import json
from pathlib import Path

from langbench.episodes import Episode, Manifest
from langbench.episodes.schema import IMPORTED_DIGEST_PREFIX
from langbench.episodes.names import EPISODE_SUFFIXES, SHARD_SUFFIX, episode_id, shard_file_name
from langbench.errors import LangbenchError
from langbench.pipeline.directory import RUN_SETTINGS_FILE as RUN_SETTINGS
from langbench.pipeline.seeds import split_key
from langbench.resources import data_file
from langbench.validate.report import ValidationReport

MANIFEST_CHECK = "manifest"
PROVENANCE_CHECK = "seed_record"


def is_imported(manifest: Manifest) -> bool:
    return manifest.template_digest.startswith(IMPORTED_DIGEST_PREFIX)


@functools.lru_cache(maxsize=1)
def installed_digests() -> tuple[str, str]:
    """(template digest, catalogue digest) of the installed package, as generate records them."""
    from langbench.templates import load_library

    return load_library().digest, hashlib.sha256(data_file("catalogue.yaml").read_bytes()).hexdigest()


def manifest_problems(directory: Path, manifest: Manifest, digests: tuple[str, str]) -> list[str]:
    """What the manifest claims that the directory, the counts or the installed package contradict."""
    problems = []
    listed = [shard.file for shard in manifest.shards]
    if len(set(listed)) != len(listed):
        problems.append("a shard is listed twice")
    for path in sorted(p for suffix in EPISODE_SUFFIXES for p in directory.glob(f"*{suffix}")):
        if path.name not in listed:
            problems.append(f"{path.name} is on disk but not listed in manifest.json")
    total = sum(shard.episodes for shard in manifest.shards)
    if total != manifest.episodes:
        problems.append(f"episodes says {manifest.episodes} but its shards list {total}")
    if not is_imported(manifest):
        for index, shard in enumerate(manifest.shards):
            suffix = next((s for s in EPISODE_SUFFIXES if shard.file.endswith(s)), SHARD_SUFFIX)
            wanted = shard_file_name(manifest.split, index, suffix)
            size = min(manifest.shard_size, manifest.episodes - index * manifest.shard_size)
            if shard.file != wanted:
                problems.append(f"shard {index} is {shard.file}, expected {wanted}")
            elif shard.episodes != size:
                problems.append(f"{shard.file} lists {shard.episodes} episodes; shard_size {manifest.shard_size} gives {size}")
        if manifest.template_digest != digests[0]:
            problems.append("template_digest is not that of the installed templates (validate with the version that made it)")
    if manifest.catalogue_digest != digests[1]:
        problems.append("catalogue_digest is not that of the installed catalogue (validate with the version that made it)")
    problems.extend(_settings_problems(directory, manifest))
    return problems


def _settings_problems(directory: Path, manifest: Manifest) -> list[str]:
    """Where the run settings generate kept beside the shards disagree with the manifest."""
    path = directory / RUN_SETTINGS
    if not path.is_file():
        return []
    try:
        settings = json.loads(path.read_bytes())
        split = settings["split"]["name"]
    except (ValueError, KeyError, TypeError):
        return [f"{RUN_SETTINGS} is not valid run settings"]
    claimed = {"seed": manifest.seed, "episodes": manifest.episodes, "shard_size": manifest.shard_size,
               "template_digest": manifest.template_digest, "catalogue_digest": manifest.catalogue_digest,
               "meshes_digest": manifest.meshes_digest}
    differ = [name for name, value in claimed.items() if settings.get(name) != value]
    if split != manifest.split:
        differ.insert(0, "split")
    return [f"{', '.join(differ)} differ from {RUN_SETTINGS}"] if differ else []


def record_problem(episode: Episode, manifest: Manifest, shard_index: int, slot: int) -> str | None:
    """None when the episode's split, id and seed record are those of slot `slot` of shard `shard_index`."""
    if episode.split != manifest.split:
        return f"split is {episode.split!r}, manifest says {manifest.split!r}"
    if is_imported(manifest):
        return None
    wanted_id = episode_id(manifest.split, shard_index, slot)
    if episode.episode_id != wanted_id:
        return f"episode_id should be {wanted_id} at its place in the split"
    wanted = [manifest.seed, split_key(manifest.split), shard_index, slot]
    if len(episode.seed) != 5 or episode.seed[:4] != wanted or episode.seed[4] < 0:
        return f"seed record {episode.seed} is not [{', '.join(map(str, wanted))}, try] of seed {manifest.seed}"
    return None


def check_manifest(directory: Path, split: str, manifest: Manifest, report: ValidationReport,
                   digests: tuple[str, str] | None = None) -> None:
    """Tally every contradiction between the manifest and what is on disk or installed."""
    try:
        problems = manifest_problems(directory, manifest, digests or installed_digests())
    except LangbenchError as exc:
        problems = [f"cannot check: {exc}"]
    tally = report.tally(MANIFEST_CHECK)
    if not problems:
        tally.record(True, split)
    for problem in problems:
        tally.record(False, f"{split}/manifest.json: {problem}")
