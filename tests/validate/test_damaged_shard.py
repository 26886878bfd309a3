"""validate after one damaged shard: the shard is reported once, and the checks that need it are left out, not failed."""

from __future__ import annotations

import gzip
import json
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner

from langbench.cli import cli
from langbench.episodes import read_manifest, write_manifest
from langbench.episodes.shards import sha256_file
from langbench.pipeline.generate import GenerateSettings, generate_split
from langbench.episodes.splits import load_splits

EVAL = "context"  # two families, so a missing shard leaves a family short of its scheduled share


@pytest.fixture(scope="module")
def root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Train (4 episodes) and context (4 episodes), each in two shards of two."""
    root = tmp_path_factory.mktemp("damaged")
    splits = load_splits()
    for name in ("train", EVAL):
        generate_split(GenerateSettings(splits[name], episodes=4, seed=3, workers=1, shard_size=2), root / name)
    return root


def validate(directory: Path) -> tuple[int, dict, str]:
    as_json = CliRunner().invoke(cli, ["validate", str(directory), "--json"], catch_exceptions=False)
    text = CliRunner().invoke(cli, ["validate", str(directory)], catch_exceptions=False)
    return as_json.exit_code, json.loads(as_json.output), text.output


def failures(report: dict) -> dict[str, int]:
    return {name: tally["failed"] for name, tally in report["checks"].items() if tally["failed"]}


def test_the_undamaged_root_passes_every_check(root: Path) -> None:
    code, report, text = validate(root)
    assert code == 0 and not failures(report) and report["left_out"] == {} and report["damaged_shards"] == []
    assert text.strip().endswith("OK: 8 episodes checked")


def test_a_damaged_evaluation_shard_is_reported_once_and_its_split_mix_left_out(root: Path, tmp_path: Path) -> None:
    copy = shutil.copytree(root, tmp_path / "copy")
    victim = copy / EVAL / f"{EVAL}-00001.jsonl.gz"
    data = bytearray(victim.read_bytes())
    data[len(data) // 2] ^= 0xFF  # same size, other bytes
    victim.write_bytes(bytes(data))
    code, report, text = validate(copy)
    assert code == 1 and not report["ok"]
    assert failures(report) == {"checksum": 1}, "only the damaged shard fails; nothing that follows from it"
    assert report["checks"]["checksum"]["examples"] == [f"{EVAL}/{EVAL}-00001.jsonl.gz: sha256 differs from the manifest"]
    assert report["damaged_shards"] == [f"{EVAL}/{EVAL}-00001.jsonl.gz"]
    assert report["left_out"] == {"mix_as_scheduled": [EVAL]}
    assert (report["episodes"], report["episodes_listed"]) == (6, 8)
    assert report["checks"]["eval_houses_unseen"]["passed"] == 2  # train is whole: what was read is still checked against it
    assert "FAILED: 6 of 8 episodes checked (1 damaged shard not read whole)" in text
    assert f"left out: mix_as_scheduled for {EVAL} (needs the damaged shard)" in text
    assert text.count(f"{EVAL}-00001.jsonl.gz") == 1


def test_a_damaged_train_shard_leaves_out_what_evaluation_checks_against_train(root: Path, tmp_path: Path) -> None:
    copy = shutil.copytree(root, tmp_path / "copy")
    (copy / "train" / "train-00000.jsonl.gz").unlink()
    code, report, _ = validate(copy)
    assert code == 1 and failures(report) == {"checksum": 1}
    assert report["checks"]["checksum"]["examples"] == ["train/train-00000.jsonl.gz: missing"]
    assert report["left_out"] == {"eval_houses_unseen": [EVAL], "eval_instructions_unseen": [EVAL],
                                  "instructions_spread": ["train"], "mix_as_scheduled": ["train"]}
    assert "eval_houses_unseen" not in report["checks"]


def test_a_shard_with_a_bad_line_is_one_schema_failure_not_also_a_count_failure(root: Path, tmp_path: Path) -> None:
    copy = shutil.copytree(root, tmp_path / "copy")
    shard = copy / EVAL / f"{EVAL}-00000.jsonl.gz"
    first = gzip.decompress(shard.read_bytes()).splitlines()[0]
    shard.write_bytes(gzip.compress(first + b"\n{not json\n"))
    manifest = read_manifest(copy / EVAL)  # the manifest updated to match, as a careless edit would
    manifest.shards[0].sha256, manifest.shards[0].bytes = sha256_file(shard), shard.stat().st_size
    write_manifest(copy / EVAL, manifest)
    code, report, _ = validate(copy)
    assert code == 1 and failures(report) == {"schema": 1}
    assert report["checks"]["schema"]["examples"][0].startswith(f"{shard}:2: not valid JSON")
    assert report["left_out"] == {"mix_as_scheduled": [EVAL]} and (report["episodes"], report["episodes_listed"]) == (7, 8)
