"""Validate a dataset directory: every shard of every split, each episode through every check."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from langbench.episodes import Episode
from langbench.episodes.discovery import unlisted_split_directories
from langbench.episodes.shards import sha256_file
from langbench.errors import LangbenchError, ShardError
from langbench.files import regular_size
from langbench.episodes.reader import dataset_splits, read_episodes, split_manifest, split_shards
from langbench.episodes.splits import train_splits
from langbench.validate.checks import EPISODE_CHECKS, REPLAN_CHECK, check_optimal
from langbench.validate.hygiene import SplitHygiene, TrainMemory
from langbench.validate.provenance import PROVENANCE_CHECK, check_manifest, record_problem
from langbench.validate.rederive import REDERIVE_CHECK, Rederiver, sampled_slots
from langbench.validate.release import IMPORT_CHECKS, ReleaseAudit, check_imported_optimal, is_imported
from langbench.validate.report import ValidationReport
from langbench.world import Catalogue, load_catalogue

if TYPE_CHECKING:
    from langbench.scenes.recheck import PoseRecheck

PHYSICS_CHECK = "physics"
SPLIT_DIRECTORY_CHECK = "split_directory"


@dataclass(frozen=True)
class ValidateOptions:
    """The optional, slower checks: pybullet re-settling (with the meshes the data was made with) and a fresh optimal search."""

    physics: bool = False
    replan: bool = False
    mesh_dir: Path | None = None
    rederive: bool = False  # regenerate episodes from their seed records and compare the bytes
    sample: int | None = None  # with rederive: episodes per shard (None: all)
    against: Path | None = None  # another dataset root whose train split the evaluation splits must not overlap


def check_physics(episode: Episode, recheck: "PoseRecheck") -> str | None:
    """None when every stored object stays at rest (within 5 mm and 2 degrees) when its scene is settled fully again."""
    poses = [(obj.id, obj.category, obj.receptacle, obj.position, obj.orientation) for obj in episode.objects]
    return recheck.problem(episode.house_id, poses)


def _record(report: ValidationReport, name: str, episode: Episode, check: Callable[[], "str | None"]) -> None:
    """Run one check; an episode the check cannot even read (unknown category, bad goal) fails it."""
    try:
        problem = check()
    except (LangbenchError, KeyError, ValueError) as exc:
        problem = f"cannot check: {type(exc).__name__}: {exc}"
    report.tally(name).record(problem is None, f"{episode.episode_id}: {problem}")


def _check_episode(episode: Episode, catalogue: Catalogue, report: ValidationReport, options: ValidateOptions,
                   recheck: "PoseRecheck | None") -> None:
    imported = is_imported(episode)
    for name, check in (IMPORT_CHECKS if imported else EPISODE_CHECKS).items():
        _record(report, name, episode, lambda check=check: check(episode, catalogue))
    if options.replan:
        replan = check_imported_optimal if imported else check_optimal
        _record(report, REPLAN_CHECK, episode, lambda: replan(episode, catalogue))
    if recheck is not None:
        _record(report, PHYSICS_CHECK, episode, lambda: check_physics(episode, recheck))


def _validate_split(split: str, directory: Path, catalogue: Catalogue, report: ValidationReport,
                    hygiene: SplitHygiene, options: ValidateOptions, recheck: "PoseRecheck | None", audit: ReleaseAudit) -> None:
    manifest = split_manifest(directory)
    train = train_splits()  # the packaged role: train splits' episodes are the train side of hygiene
    if recheck is not None and manifest.meshes_digest != recheck.meshes_digest:
        wanted = "the mesh directory it was generated with (--meshes)" if manifest.meshes_digest else "no --meshes"
        raise ShardError(f"physics: this split's meshes_digest does not match; re-settle it with {wanted}", directory / "manifest.json")
    hygiene.begin_split(split, manifest, train=split in train)
    check_manifest(directory, split, manifest, report)
    rederiver = Rederiver(directory, manifest, options.mesh_dir) if options.rederive else None
    report.episodes_listed += manifest.episodes
    complete = True  # every shard read whole: the checks over the whole split can run
    for shard_index, shard in enumerate(manifest.shards):
        again = sampled_slots(shard_index, shard.episodes, options.sample)
        path = directory / shard.file
        checksum = report.tally("checksum")
        problem = None if path.exists() else "missing"
        if problem is None:
            try:
                size = regular_size(path)
                digest = sha256_file(path) if size == shard.bytes else None  # a file of another size is not hashed at all
            except (LangbenchError, OSError) as exc:
                problem = getattr(exc, "message", None) or str(exc)
            else:
                if digest is None:
                    problem = f"{size:,} bytes, the manifest says {shard.bytes:,}"
                elif digest != shard.sha256:
                    problem = "sha256 differs from the manifest"
        if problem is not None:
            checksum.record(False, f"{split}/{shard.file}: {problem}")
            report.damage(f"{split}/{shard.file}")
            complete = False
            continue
        checksum.record(True, shard.file)
        schema = report.tally("schema")
        count = 0
        try:
            for slot, episode in enumerate(read_episodes(path)):
                count += 1
                schema.record(True, episode.episode_id)
                problem = record_problem(episode, manifest, shard_index, slot)
                report.tally(PROVENANCE_CHECK).record(problem is None, f"{episode.episode_id}: {problem}")
                _check_episode(episode, catalogue, report, options, recheck)
                if rederiver is not None and (again is None or slot in again):
                    _record(report, REDERIVE_CHECK, episode, lambda: rederiver.problem(episode))
                if is_imported(episode):
                    audit.observe(episode, train=split in train)
                elif split in train:
                    hygiene.observe_train(episode)
                else:
                    hygiene.observe_eval(episode)
        except LangbenchError as exc:
            schema.record(False, str(exc))
            report.damage(f"{split}/{shard.file}")
            complete = False
            report.episodes += count
            continue  # its episode count follows from the damage: reported once, under schema
        report.episodes += count
        report.tally("episode_count").record(
            count == shard.episodes, f"{split}/{shard.file}: {count} episodes, manifest says {shard.episodes}"
        )
    hygiene.end_split(complete)


AGAINST_PREFIX = "against_"


def remember_train(root: Path, memory: TrainMemory) -> int:
    """Keep every instruction and house of the train splits under `root`, each shard checked against its manifest."""
    train = set(train_splits())
    found = 0
    for split, directory in dataset_splits(root).items():
        if split not in train:
            continue
        for path, shard in split_shards(directory):
            for episode in read_episodes(path, shard):  # checked against its manifest entry first
                memory.remember(episode)
                found += 1
    if not found:
        raise LangbenchError(f"--against: no train split ({', '.join(sorted(train))}) with episodes here", root)
    return found


def validate_dataset(directory: Path, catalogue: Catalogue | None = None,
                     options: ValidateOptions = ValidateOptions()) -> ValidationReport:
    """Run every check over every shard of a split directory or of every split under a dataset root.

    Split hygiene compares the train split with the others found under the same root, and with
    `options.against` the train split of another root too; a directory without any manifest is a
    LangbenchError.
    """
    catalogue = catalogue or load_catalogue()
    splits = dataset_splits(directory)
    report = ValidationReport()
    against = None
    if options.against is not None:
        against = TrainMemory(catalogue, report.tally, prefix=AGAINST_PREFIX)
        remember_train(options.against, against)
    hygiene = SplitHygiene(catalogue, report, against)
    audit = ReleaseAudit(catalogue, report)
    recheck = None
    if options.physics:
        from langbench.scenes.recheck import PoseRecheck

        recheck = PoseRecheck(catalogue, options.mesh_dir)
    orphans = report.tally(SPLIT_DIRECTORY_CHECK)
    for orphan in unlisted_split_directories(directory):
        orphans.record(False, f"{orphan.name}: holds shards but no manifest.json (an interrupted generate? rerun it to finish)")
    try:
        for split, path in splits.items():
            orphans.record(True, split)
            _validate_split(split, path, catalogue, report, hygiene, options, recheck, audit)
    finally:
        if recheck is not None:
            recheck.close()
    return report
