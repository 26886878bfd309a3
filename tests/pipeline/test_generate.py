"""Generation contracts: determinism across workers, resume after interruption, one writer per directory."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from langbench.episodes import read_manifest, read_shard
from langbench.errors import LangbenchError
from langbench.pipeline import shard
from langbench.pipeline.directory import LOCK, directory_lock
from langbench.pipeline.generate import GenerateSettings, generate_split, shard_jobs
from langbench.pipeline.shard import make_shard
from langbench.episodes.splits import load_splits

TRAIN = load_splits()["train"]


def shard_bytes(directory: Path) -> dict[str, bytes]:
    return {path.name: path.read_bytes() for path in sorted(directory.glob("*.jsonl.gz"))}


def test_one_and_two_workers_write_identical_bytes(small_train: Path, tmp_path: Path) -> None:
    parallel = tmp_path / "parallel"
    generate_split(GenerateSettings(TRAIN, episodes=12, seed=7, workers=2, shard_size=4), parallel)
    assert shard_bytes(parallel) == shard_bytes(small_train)
    assert read_manifest(parallel).shards == read_manifest(small_train).shards


def test_other_seed_gives_other_episodes(small_train: Path, tmp_path: Path) -> None:
    other = tmp_path / "other"
    generate_split(GenerateSettings(TRAIN, episodes=4, seed=8, workers=1, shard_size=4), other)
    first = next(read_shard(sorted(other.glob("*.jsonl.gz"))[0]))
    original = next(read_shard(sorted(small_train.glob("*.jsonl.gz"))[0]))
    assert first.objects != original.objects


def test_episodes_record_their_seed_and_are_unique(small_train: Path) -> None:
    episodes = [e for path in sorted(small_train.glob("*.jsonl.gz")) for e in read_shard(path)]
    assert len({e.episode_id for e in episodes}) == 12
    assert all(e.seed[0] == 7 for e in episodes)


def test_resume_rebuilds_only_missing_or_partial_shards(small_train: Path, tmp_path: Path) -> None:
    directory = tmp_path / "resume"
    generate_split(GenerateSettings(TRAIN, episodes=12, seed=7, workers=1, shard_size=4), directory)
    shards = sorted(directory.glob("*.jsonl.gz"))
    untouched = shards[0].stat().st_mtime_ns
    shards[1].write_bytes(shards[1].read_bytes()[:100])  # a partial shard, as after kill -9
    shards[2].unlink()
    (directory / "manifest.json").unlink()
    (directory / LOCK).write_text("999999999")  # stale lock of a killed run
    generate_split(GenerateSettings(TRAIN, episodes=12, seed=7, workers=1, shard_size=4), directory)
    assert shard_bytes(directory) == shard_bytes(small_train)
    assert shards[0].stat().st_mtime_ns == untouched
    assert not (directory / LOCK).exists()
    assert not list(directory.glob(".*.tmp-*"))


def test_a_live_lock_stops_a_second_writer(tmp_path: Path) -> None:
    (tmp_path / LOCK).write_text(str(os.getppid()))
    with pytest.raises(LangbenchError, match="another langbench generate"):
        with directory_lock(tmp_path):
            pass


def test_shard_sizes_cover_the_request() -> None:
    jobs = shard_jobs(TRAIN, 10, 0, 4)
    assert [job.episodes for job in jobs] == [4, 4, 2]
    assert [job.file_name for job in jobs] == ["train-00000.jsonl.gz", "train-00001.jsonl.gz", "train-00002.jsonl.gz"]


def test_manifest_lists_the_fixed_action_space(small_train: Path) -> None:
    from langbench.env.actions import action_space_names
    from langbench.world import load_catalogue

    manifest = read_manifest(small_train)
    assert manifest.action_space == action_space_names(load_catalogue())
    assert len(manifest.action_space) == 11 + 33 + 11 + 3 + 3 + 1
    assert manifest.action_space[-1] == "STOP"


def test_resuming_with_other_settings_is_refused(tmp_path: Path) -> None:
    directory = tmp_path / "settings"
    generate_split(GenerateSettings(TRAIN, episodes=4, seed=7, workers=1, shard_size=4), directory)
    before = shard_bytes(directory)
    with pytest.raises(LangbenchError, match="seed differ"):
        generate_split(GenerateSettings(TRAIN, episodes=4, seed=8, workers=1, shard_size=4), directory)
    with pytest.raises(LangbenchError, match="episodes differ"):
        generate_split(GenerateSettings(TRAIN, episodes=8, seed=7, workers=1, shard_size=4), directory)
    assert shard_bytes(directory) == before  # nothing of the first run was touched


CUBE_OBJ = "".join(f"v {x} {y} {z}\n" for x in (0, 1) for y in (0, 1) for z in (0, 1)) + "".join(
    f"f {a} {b} {c}\n" for a, b, c in [
        (1, 3, 2), (2, 3, 4), (5, 6, 7), (6, 8, 7), (1, 2, 5), (2, 6, 5),
        (3, 7, 4), (4, 7, 8), (1, 5, 3), (3, 5, 7), (2, 4, 6), (4, 8, 6),
    ]
)


def test_real_meshes_replace_primitives_in_generation(tmp_path: Path) -> None:
    meshes = tmp_path / "meshes"
    meshes.mkdir()
    for category in ("apple", "ball", "plum", "peach", "orange", "pear", "lemon", "strawberry"):
        (meshes / f"{category}.obj").write_text(CUBE_OBJ)  # round fruit become boxes: they cannot roll
    plain, meshed = tmp_path / "plain", tmp_path / "meshed"
    generate_split(GenerateSettings(TRAIN, episodes=3, seed=7, workers=1, shard_size=3), plain)
    manifest = generate_split(GenerateSettings(TRAIN, episodes=3, seed=7, workers=1, shard_size=3, mesh_dir=meshes), meshed)
    assert manifest.meshes_digest and read_manifest(plain).meshes_digest is None
    poses = lambda d: [(o.id, o.position) for p in sorted(d.glob("*.jsonl.gz")) for e in read_shard(p) for o in e.objects]  # noqa: E731
    assert poses(plain) != poses(meshed)


def test_round_size_does_not_change_a_shard(monkeypatch: pytest.MonkeyPatch) -> None:
    job = shard_jobs(TRAIN, 6, seed=3, shard_size=6)[0]
    whole = make_shard(job)
    monkeypatch.setattr(shard, "ROUND", 2)  # other batches for physics, other order of tries
    assert make_shard(job).data == whole.data


def test_manifest_counts_scenes_accepted_at_rest_and_simulated(small_train: Path) -> None:
    from langbench.scenes.settling import AT_REST, SettleReason

    manifest = read_manifest(small_train)
    assert set(manifest.settling) <= {AT_REST} | {reason.value for reason in SettleReason}
    drafted = sum(manifest.settling.values())  # every candidate that got as far as a scene, counted once
    assert manifest.episodes <= drafted <= manifest.episodes + sum(manifest.rejections.values())
    assert manifest.settling.get(AT_REST, 0) > 0


def test_rejections_are_counted_under_their_reasons_string() -> None:
    from langbench.errors import RejectionReason

    job = shard_jobs(load_splits()["spatial_relationships"], 6, seed=2, shard_size=6)[0]
    rejections = make_shard(job).rejections  # a house sometimes has no anchor whose direction would decide
    assert rejections == {"receptacle_has_no_neighbour": 1} and RejectionReason.NO_NEIGHBOUR.value in rejections
