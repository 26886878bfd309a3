"""What a user may throw at langbench, and what it must answer: one line naming what and where, exit 2.

Read top to bottom as a list: damaged shards (every reader checks them against the manifest), a
manifest that lies (validate trusts none of it), re-derivation from seed records, bad split files,
requests too large to make, unreachable clusters, unwritable or full disks, and the frictions a
newcomer meets (stdout noise, export of a whole dataset, render's marks and labels).
(The agents helper keeps what an agent may throw at evaluate in test_bad_input_agents.py.)
"""

from __future__ import annotations

import errno
import gzip
import json
import os
import pickle
import shutil
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import orjson
import pytest
from click.testing import CliRunner, Result

from langbench.cli import cli
from langbench.episodes import read_manifest, write_manifest
from langbench.episodes.shards import sha256_file
from tests.one_line import assert_one_line_error
from tests.importers.release_format import BLACK_TABLE, SINK, ReleaseBuilder, move

ROOT = Path(__file__).resolve().parents[2]


def run(*args: str) -> Result:
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


@pytest.fixture()
def split(small_train: Path, tmp_path: Path) -> Path:
    """A private copy of the 12-episode train split (3 shards of 4)."""
    copy = tmp_path / "data" / "train"
    shutil.copytree(small_train, copy)
    return copy


def shard_path(directory: Path, index: int) -> Path:
    return directory / read_manifest(directory).shards[index].file


def edit_lines(directory: Path, index: int, edit: Callable[[list[dict[str, Any]]], list[dict[str, Any]]],
               fix_manifest: bool = True) -> Path:
    """Rewrite shard `index` through `edit` on its records; with `fix_manifest` its checksum and counts are made to agree."""
    path = shard_path(directory, index)
    records = [orjson.loads(line) for line in gzip.decompress(path.read_bytes()).splitlines()]
    path.write_bytes(gzip.compress(b"".join(orjson.dumps(r, option=orjson.OPT_SORT_KEYS) + b"\n" for r in edit(records)), mtime=0))
    if fix_manifest:
        manifest = read_manifest(directory)
        entry = manifest.shards[index]
        entry.sha256, entry.bytes = sha256_file(path), path.stat().st_size
        manifest.episodes += len(edit(records)) - entry.episodes
        entry.episodes = len(edit(records))
        write_manifest(directory, manifest)
    return path


def edit_manifest(directory: Path, **changes: Any) -> None:
    path = directory / "manifest.json"
    path.write_text(json.dumps({**json.loads(path.read_text()), **changes}))


def unwritable_directory(tmp_path: Path) -> Path:
    """A directory this process really cannot write in: a mode-555 one, or (as root, who ignores modes) /sys/kernel."""
    candidate = tmp_path / "read-only"
    candidate.mkdir()
    candidate.chmod(0o555)
    for directory in (candidate, Path("/sys/kernel")):
        try:
            (directory / "probe").touch()
            (directory / "probe").unlink()
        except OSError:
            return directory
    pytest.fail("no unwritable directory to test with")


# --- 2. Every reader checks each shard against the manifest --------------------------------------------------


def test_zero_byte_shard_is_refused_by_stats_evaluate_render_and_export(split: Path, tmp_path: Path) -> None:
    shard = shard_path(split, 1)
    shard.write_bytes(b"")
    for args in (["stats", str(split)], ["evaluate", "--data", str(split), "--agent", "random"],
                 ["render", str(shard), "--out", str(tmp_path / "x.png")], ["export-pddl", str(split), "--out", str(tmp_path / "p")]):
        assert_one_line_error(run(*args), shard.name, "sha256 differs from manifest.json")
    assert not (tmp_path / "p").exists() and not (tmp_path / "x.png").exists()


def test_shard_missing_its_last_line_is_refused(split: Path) -> None:
    shard = edit_lines(split, 2, lambda records: records[:-1], fix_manifest=False)
    assert_one_line_error(run("stats", str(split)), shard.name, "sha256")
    assert_one_line_error(run("evaluate", "--data", str(split), "--agent", "random"), shard.name, "sha256")


def test_episode_count_is_checked_even_when_the_checksum_was_refixed(split: Path) -> None:
    shard = edit_lines(split, 2, lambda records: records[:-1])
    manifest = read_manifest(split)
    manifest.shards[2].episodes = 4  # the checksum agrees, the count does not
    manifest.episodes = 12
    write_manifest(split, manifest)
    assert_one_line_error(run("stats", str(split)), shard.name, "holds 3 episodes but manifest.json lists 4")
    assert_one_line_error(run("evaluate", "--data", str(split), "--agent", "random"), shard.name, "holds 3 episodes")


def test_manifest_total_that_is_not_the_sum_of_its_shards_is_refused(split: Path) -> None:
    edit_manifest(split, episodes=13)
    assert_one_line_error(run("stats", str(split)), "manifest.json", "episodes says 13 but its shards list 12")


def test_no_verify_reads_a_damaged_shard_anyway(split: Path) -> None:
    edit_lines(split, 2, lambda records: records[:-1], fix_manifest=False)
    result = run("stats", str(split), "--no-verify", "--json")
    assert result.exit_code == 0 and json.loads(result.output)["splits"]["train"]["episodes"] == 11
    result = run("evaluate", "--data", str(split), "--agent", "random", "--no-verify", "--json")
    assert result.exit_code == 0 and json.loads(result.output)["splits"]["train"]["episodes"] == 11


def test_stats_refuses_a_plan_that_is_a_string(split: Path) -> None:
    def string_plan(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
        records[1]["plan"] = "nav(sink)"
        return records

    shard = edit_lines(split, 0, string_plan)
    assert_one_line_error(run("stats", str(split)), f"{shard.name}:2", "plan is str, expected list")


def test_stats_refuses_an_instruction_that_is_a_number(split: Path) -> None:
    def number(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
        records[0]["instruction"] = 42
        return records

    shard = edit_lines(split, 0, number)
    assert_one_line_error(run("stats", str(split)), f"{shard.name}:1", "instruction is int, expected str")


@pytest.mark.parametrize("field, value, message", [
    ("plan", [1, 2], "plan[] is int, expected str"),
    ("objects", [{"category": "apple", "id": "apple_1", "orientation": [0, 0, 0, 1], "position": [0, 0, 0], "receptacle": 5}],
     "objects[].receptacle is int, expected str"),
    ("binding", {"object": ["apple"]}, "binding[] is list, expected str"),
])
def test_stats_checks_the_type_of_every_field_it_reads(split: Path, field: str, value: Any, message: str) -> None:
    def retype(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
        records[0][field] = value
        return records

    shard = edit_lines(split, 0, retype)
    assert_one_line_error(run("stats", str(split)), f"{shard.name}:1", message)


def test_evaluate_refuses_a_field_of_the_wrong_type(split: Path) -> None:
    def number(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
        records[0]["instruction"] = 42
        return records

    shard = edit_lines(split, 0, number)
    assert_one_line_error(run("evaluate", "--data", str(split), "--agent", "random"), f"{shard.name}:1", "instruction")


def test_render_refuses_a_shard_without_a_manifest_unless_no_verify(split: Path, tmp_path: Path) -> None:
    alone = tmp_path / "alone.jsonl.gz"
    shutil.copy(shard_path(split, 0), alone)
    assert_one_line_error(run("render", str(alone), "--out", str(tmp_path / "x.png")), "alone.jsonl.gz", "no manifest.json")
    assert run("render", str(alone), "--out", str(tmp_path / "x.png"), "--no-verify").exit_code == 0


# --- 3. validate trusts nothing in the manifest --------------------------------------------------------------


def validate_json(directory: Path, *extra: str) -> dict[str, Any]:
    result = run("validate", str(directory), "--json", *extra)
    report = json.loads(result.output)
    assert result.exit_code == (0 if report["ok"] else 1)
    return report


def failed(report: dict[str, Any], check: str) -> list[str]:
    assert report["checks"][check]["failed"] > 0, report["checks"][check]
    return report["checks"][check]["examples"]


def test_validate_refuses_an_episode_total_the_shards_do_not_hold(split: Path) -> None:
    edit_manifest(split, episodes=13)
    assert "episodes says 13 but its shards list 12" in failed(validate_json(split), "manifest")[0]


def test_validate_finds_a_shard_on_disk_the_manifest_does_not_list(split: Path) -> None:
    manifest = read_manifest(split)
    dropped = manifest.shards.pop()
    manifest.episodes -= dropped.episodes
    write_manifest(split, manifest)
    assert any(f"{dropped.file} is on disk but not listed" in line for line in failed(validate_json(split), "manifest"))


def test_validate_finds_an_edited_seed(split: Path) -> None:
    edit_manifest(split, seed=8)
    report = validate_json(split)
    assert "seed record [7," in failed(report, "seed_record")[0]
    assert any("seed" in line and ".langbench-run.json" in line for line in failed(report, "manifest"))


def test_validate_finds_an_edited_template_digest(split: Path) -> None:
    edit_manifest(split, template_digest="0" * 64)
    assert any("template_digest is not that of the installed templates" in line for line in failed(validate_json(split), "manifest"))


def test_validate_finds_an_edited_split_name(split: Path) -> None:
    edit_manifest(split, split="rephrasing")
    assert "split is 'train', manifest says 'rephrasing'" in failed(validate_json(split), "seed_record")[0]


def test_validate_finds_an_episode_whose_seed_record_was_edited(split: Path) -> None:
    def reseed(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
        records[2]["seed"][3] = 0  # claims the slot of the shard's first episode
        return records

    edit_lines(split, 0, reseed)
    assert failed(validate_json(split), "seed_record")[0].startswith("train-00000-00002: seed record")


# --- 4. validate --rederive proves episodes from their seed records ------------------------------------------


def test_rederive_regenerates_every_episode_byte_for_byte(split: Path) -> None:
    report = validate_json(split, "--rederive")
    assert report["ok"] and report["checks"]["rederived"] == {"passed": 12, "failed": 0, "examples": []}


def test_rederive_catches_an_edited_instruction_whose_checksum_was_refixed(split: Path) -> None:
    def reword(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
        records[3]["instruction"] = "Bring every apple to the sofa."
        return records

    edit_lines(split, 1, reword)
    assert validate_json(split)["ok"]  # nothing else can tell
    report = validate_json(split, "--rederive")
    assert failed(report, "rederived") == ["train-00001-00003: differs from what its seed record gives in instruction"]


def test_rederive_sample_checks_k_episodes_per_shard(split: Path) -> None:
    assert validate_json(split, "--rederive", "--sample", "1")["checks"]["rederived"]["passed"] == 3
    assert_one_line_error(run("validate", str(split), "--sample", "1"), "--sample", "--rederive")


# --- 5. Split files ------------------------------------------------------------------------------------------


def splits_file(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "splits.yaml"
    path.write_text(text)
    return path


def test_clutter_beyond_what_a_house_holds_names_the_field_and_the_maximum(tmp_path: Path) -> None:
    path = splits_file(tmp_path, "splits:\n  crowded:\n    datasets: [rephrasing]\n    houses: test\n    clutter: [300, 400]\n")
    result = run("generate", "--split", "crowded", "--num-episodes", "1", "--splits-file", str(path), "--out", str(tmp_path / "o"))
    assert_one_line_error(result, "splits.crowded.clutter", "at most 69 objects fit")
    assert not (tmp_path / "o").exists()


def test_clutter_range_upside_down_is_one_line(tmp_path: Path) -> None:
    path = splits_file(tmp_path, "splits:\n  odd:\n    datasets: [rephrasing]\n    clutter: [50, 10]\n")
    result = run("generate", "--split", "odd", "--splits-file", str(path), "--out", str(tmp_path / "o"))
    assert_one_line_error(result, "splits.yaml", "splits.odd.clutter", "low <= high")


def test_split_name_that_is_not_an_identifier_is_refused_before_writing(tmp_path: Path) -> None:
    path = splits_file(tmp_path, "splits:\n  ../escape:\n    datasets: [rephrasing]\n")
    result = run("generate", "--split", "all", "--num-episodes", "1", "--splits-file", str(path), "--out", str(tmp_path / "o" / "root"))
    assert_one_line_error(result, "'../escape'", "not an identifier")
    assert not (tmp_path / "o").exists()


def test_broken_yaml_names_its_line(tmp_path: Path) -> None:
    path = splits_file(tmp_path, "splits:\n  a:\n    datasets: [rephrasing\n    houses: test\n")
    assert_one_line_error(run("generate", "--splits-file", str(path), "--out", str(tmp_path / "o")), "splits.yaml:4", "not valid YAML")


# --- 6, 7. Requests too large, clusters that do not answer ---------------------------------------------------


def test_episode_count_beyond_any_split_is_refused_before_allocating(tmp_path: Path) -> None:
    out = tmp_path / "o"
    result = run("generate", "--split", "rephrasing", "--num-episodes", "1000000000000", "--out", str(out))
    assert_one_line_error(result, "rephrasing", "2,000,000,000 shards", "at most 100,000 shards")
    assert not out.exists()


def test_count_beyond_what_a_split_can_supply_is_refused(tmp_path: Path) -> None:
    result = run("generate", "--split", "train", "--num-episodes", "40000000", "--out", str(tmp_path / "o"))
    assert_one_line_error(result, "40000000 episodes asked for", "at most 10,000,000")
    assert not (tmp_path / "o" / "train" / ".langbench.lock").exists()


def test_distinct_count_beyond_the_distinct_instructions_is_refused(tmp_path: Path) -> None:
    path = splits_file(tmp_path, "splits:\n  unique:\n    datasets: [train]\n    houses: train\n"
                                 "    categories: training\n    instructions: distinct\n")
    result = run("generate", "--split", "unique", "--num-episodes", "9000000", "--splits-file", str(path),
                 "--out", str(tmp_path / "o"))
    assert_one_line_error(result, "9000000 distinct instructions asked for")
    assert not (tmp_path / "o" / "unique" / ".langbench.lock").exists()


def test_unreachable_ray_address_fails_at_once(tmp_path: Path) -> None:
    result = run("generate", "--split", "rephrasing", "--num-episodes", "1", "--executor", "ray",
                 "--ray-address", "127.0.0.1:1", "--out", str(tmp_path / "o"))
    assert_one_line_error(result, "--ray-address", "127.0.0.1:1")
    assert not (tmp_path / "o").exists()


# --- Tracebacks that became one-line errors ------------------------------------------------------------------


def test_seed_beyond_64_bits_is_refused_and_leaves_nothing(tmp_path: Path) -> None:
    out = tmp_path / "o"
    result = run("generate", "--split", "rephrasing", "--num-episodes", "1", "--seed", str(2**64), "--out", str(out))
    assert result.exit_code == 2 and "--seed" in result.output and "Traceback" not in result.output
    assert not out.exists()
    from langbench.errors import LangbenchError
    from langbench.pipeline.generate import GenerateSettings, generate_split
    from langbench.episodes.splits import load_splits

    with pytest.raises(LangbenchError, match="--seed"):
        generate_split(GenerateSettings(load_splits()["rephrasing"], 1, 2**64), out / "rephrasing")
    assert not out.exists()


def test_settings_of_a_run_that_made_no_shard_do_not_block_the_directory(tmp_path: Path) -> None:
    out = tmp_path / "o"
    (out / "rephrasing").mkdir(parents=True)
    (out / "rephrasing" / ".langbench-run.json").write_text('{"seed": 5}')
    result = run("generate", "--split", "rephrasing", "--num-episodes", "1", "--out", str(out), "--workers", "1")
    assert result.exit_code == 0, result.output


def test_render_into_a_missing_directory(split: Path, tmp_path: Path) -> None:
    result = run("render", str(shard_path(split, 0)), "--out", str(tmp_path / "nowhere" / "x.png"))
    assert_one_line_error(result, "nowhere", "directory does not exist")


def test_read_only_output_for_generate_export_and_render(split: Path, tmp_path: Path) -> None:
    locked = unwritable_directory(tmp_path)
    assert_one_line_error(run("generate", "--split", "rephrasing", "--num-episodes", "1", "--out", str(locked)),
                          str(locked), "cannot")
    assert_one_line_error(run("export-pddl", str(split), "--out", str(locked / "pddl")), str(locked), "cannot write")
    assert_one_line_error(run("render", str(shard_path(split, 0)), "--out", str(locked / "x.png")), "x.png", "cannot write")
    assert_one_line_error(run("export", str(split), "--format", "parquet", "--out", str(locked / "pq")), "cannot write")
    release = release_file(tmp_path / "new_scenes.pickle")
    assert_one_line_error(run("import-llarp", str(release), "--out", str(locked / "imported")), str(locked), "cannot write")


def release_file(path: Path) -> Path:
    """A one-episode file in the official release's format."""
    builder = ReleaseBuilder()
    move(builder, "024_bowl.object_config.json", "024_bowl_:0000", "bowl", BLACK_TABLE, SINK)
    return builder.write(path)


def test_release_file_of_the_wrong_shape_is_one_line(tmp_path: Path) -> None:
    path = tmp_path / "new_scenes.pickle"
    path.write_bytes(pickle.dumps({"all_eps": [], "idx_to_name": [1, 2], "all_transforms": []}))
    result = run("import-llarp", str(path), "--out", str(tmp_path / "o"))
    assert_one_line_error(result, "new_scenes.pickle", "not the release's format")


def test_full_disk_during_generate_names_the_file_removes_the_tmp_and_releases_the_lock(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    real_fsync = os.fsync

    def full_for_shards(fd: int) -> None:
        if ".jsonl.gz.tmp" in os.readlink(f"/proc/self/fd/{fd}"):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        real_fsync(fd)

    monkeypatch.setattr(os, "fsync", full_for_shards)
    out = tmp_path / "o"
    result = run("generate", "--split", "rephrasing", "--num-episodes", "1", "--out", str(out), "--workers", "1")
    assert_one_line_error(result, "rephrasing-00000.jsonl.gz", "No space left on device")
    left = sorted(path.name for path in (out / "rephrasing").iterdir())
    assert left == [".langbench-run.json"]  # no .tmp, no lock, no shard


# --- Newcomer frictions --------------------------------------------------------------------------------------


def test_pybullet_build_time_is_never_printed() -> None:
    code = "import langbench.scenes.physics as p; p.PhysicsWorld().close(); print('ours')"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                          env={**os.environ, "PYTHONPATH": str(ROOT)}, timeout=120)
    assert done.stdout == "ours\n" and "pybullet build time" not in done.stderr


def test_export_pddl_takes_a_dataset_root_one_folder_per_split(split: Path, tmp_path: Path) -> None:
    shutil.copytree(split, split.parent / "rephrasing_copy")
    edit_manifest(split.parent / "rephrasing_copy", split="context")
    result = run("export-pddl", str(split.parent), "--out", str(tmp_path / "p"), "--limit", "2", "--no-verify")
    assert result.exit_code == 0, result.output
    for name in ("train", "context"):
        assert (tmp_path / "p" / name / "domain.pddl").is_file()
        assert len(list((tmp_path / "p" / name).glob("*-0000?.pddl"))) == 2
    assert not list((tmp_path / "p").glob(".export-pddl-*"))


def test_export_pddl_writes_nothing_when_a_later_shard_is_damaged(split: Path, tmp_path: Path) -> None:
    shard_path(split, 2).write_bytes(b"damaged")
    out = tmp_path / "p"
    out.mkdir()
    assert_one_line_error(run("export-pddl", str(split), "--out", str(out)), "train-00002.jsonl.gz")
    assert list(out.iterdir()) == []


def test_render_rings_the_objects_the_instruction_is_about(split: Path) -> None:
    from langbench.episodes import read_shard
    from langbench.logic import from_json
    from langbench.logic.expr import atoms
    from langbench.scenes.render import instruction_objects
    from langbench.world import load_catalogue

    catalogue = load_catalogue()
    marked = 0
    for episode in read_shard(shard_path(split, 0)):
        about = instruction_objects(episode, catalogue)
        ids = {obj.id for obj in episode.objects}
        named = set(episode.binding.values())
        of_named_type = {obj.id for obj in episode.objects if any(catalogue.is_a(obj.category, kind) for kind in named)}
        assert about == of_named_type | {t for a in atoms(from_json(episode.goal)) for t in a.args if t in ids}
        assert len(about) < len(ids)  # the clutter stays unmarked
        marked += bool(about)
    assert marked


def test_route_stop_numbers_never_overlap() -> None:
    import numpy as np

    from langbench.scenes.render import _label_half, stop_labels

    rng = np.random.default_rng(0)
    metres_per_point = 10.4 / 576
    for trial in range(30):
        spots = rng.uniform(0, 4, size=(5, 2))  # few places, many visits: labels crowd together
        stops = [(float(x), float(y), "r") for x, y in spots[rng.integers(5, size=int(rng.integers(2, 25)))]]
        stops += [(float(spots[0][0]) + 0.31, float(spots[0][1]), "near")]
        labels = stop_labels(stops, metres_per_point)
        boxes = [(x, y, *_label_half(text, metres_per_point)) for x, y, text in labels]
        for i, (x, y, w, h) in enumerate(boxes):
            for x2, y2, w2, h2 in boxes[i + 1:]:
                assert abs(x - x2) >= w + w2 - 1e-9 or abs(y - y2) >= h + h2 - 1e-9, (trial, labels)
        numbers = sorted(int(n) for _, _, text in labels for n in text.split(","))
        assert numbers == list(range(len(stops)))  # every stop numbered exactly once

