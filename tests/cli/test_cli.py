"""Every command through click's CliRunner: help texts, happy paths, user errors, corrupted shards."""

from __future__ import annotations

import gzip
import json
import shutil
from pathlib import Path

import click
import pytest
from click.testing import CliRunner

from langbench.cli import cli


def all_commands(group: click.Group, prefix: tuple[str, ...] = ()) -> list[tuple[tuple[str, ...], click.Command]]:
    found = []
    for name, command in group.commands.items():
        found.append(((*prefix, name), command))
        if isinstance(command, click.Group):
            found.extend(all_commands(command, (*prefix, name)))
    return found


@pytest.mark.parametrize("path, command", all_commands(cli), ids=lambda v: " ".join(v) if isinstance(v, tuple) else "")
def test_every_command_has_help(path: tuple[str, ...], command: click.Command) -> None:
    assert command.help and command.help.strip(), f"{' '.join(path)} has no help text"
    result = CliRunner().invoke(cli, [*path, "--help"], catch_exceptions=False)
    assert result.exit_code == 0
    assert "Usage:" in result.output


def test_generate_validate_stats(tmp_path: Path) -> None:
    runner = CliRunner()
    out = tmp_path / "ds"
    result = runner.invoke(cli, ["generate", "--split", "train", "--num-episodes", "6", "--shard-size", "3",
                                 "--out", str(out), "--seed", "3", "--workers", "1"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    assert "6 episodes in 2 shards" in result.output
    validated = runner.invoke(cli, ["validate", str(out / "train"), "--json"], catch_exceptions=False)
    assert validated.exit_code == 0
    report = json.loads(validated.output)
    assert report["ok"] and report["episodes"] == 6
    assert report["checks"]["plan_replay"] == {"passed": 6, "failed": 0, "examples": []}
    stats = json.loads(runner.invoke(cli, ["stats", str(out / "train"), "--json"], catch_exceptions=False).output)["splits"]["train"]
    assert stats["episodes"] == 6 and 1 <= stats["unique_instructions"] <= 6
    assert stats["words_max"] >= stats["words_median"] >= 3


def test_validate_fails_naming_the_shard_when_one_byte_flips(small_train: Path, tmp_path: Path) -> None:
    copy = tmp_path / "train"
    shutil.copytree(small_train, copy)
    shard = sorted(copy.glob("*.jsonl.gz"))[1]
    data = bytearray(shard.read_bytes())
    data[len(data) // 2] ^= 0x01
    shard.write_bytes(bytes(data))
    result = CliRunner().invoke(cli, ["validate", str(copy)], catch_exceptions=False)
    assert result.exit_code == 1
    assert shard.name in result.output
    assert "FAILED" in result.output


def test_validate_fails_when_a_plan_is_tampered_with(small_train: Path, tmp_path: Path) -> None:
    """A shard whose checksum is made consistent but whose plan is cut short still fails plan replay."""
    from langbench.episodes import read_manifest, read_shard, write_manifest, write_shard

    copy = tmp_path / "train"
    shutil.copytree(small_train, copy)
    manifest = read_manifest(copy)
    first = copy / manifest.shards[0].file
    episodes = list(read_shard(first))
    episodes[0].plan = episodes[0].plan[:-1]
    manifest.shards[0] = write_shard(first, episodes)
    write_manifest(copy, manifest)
    report = json.loads(CliRunner().invoke(cli, ["validate", str(copy), "--json"], catch_exceptions=False).output)
    assert not report["ok"]
    assert report["checks"]["plan_replay"]["failed"] == 1
    assert episodes[0].episode_id in report["checks"]["plan_replay"]["examples"][0]


def test_missing_directory_is_one_line_exit_2(tmp_path: Path) -> None:
    result = CliRunner().invoke(cli, ["validate", str(tmp_path / "nowhere")])
    assert result.exit_code == 2
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and "manifest.json" in lines[0] and "Traceback" not in result.output


def test_corrupt_shard_line_names_shard_and_line(small_train: Path, tmp_path: Path) -> None:
    from langbench.episodes import read_manifest, write_manifest
    from langbench.episodes.shards import sha256_file

    copy = tmp_path / "train"
    shutil.copytree(small_train, copy)
    manifest = read_manifest(copy)
    shard = copy / manifest.shards[0].file
    lines = gzip.decompress(shard.read_bytes()).splitlines(keepends=True)
    lines[1] = b'{"episode_id": 5}\n'
    shard.write_bytes(gzip.compress(b"".join(lines)))
    manifest.shards[0].sha256, manifest.shards[0].bytes = sha256_file(shard), shard.stat().st_size
    write_manifest(copy, manifest)
    report = json.loads(CliRunner().invoke(cli, ["validate", str(copy), "--json"], catch_exceptions=False).output)
    assert not report["ok"]
    assert f"{shard.name}:2" in report["checks"]["schema"]["examples"][0]


def test_unknown_split_is_a_user_error(tmp_path: Path) -> None:
    result = CliRunner().invoke(cli, ["generate", "--split", "nope", "--out", str(tmp_path)])
    assert result.exit_code == 2 and "unknown split 'nope'" in result.output


def test_schema_prints_the_episode_json_schema() -> None:
    result = CliRunner().invoke(cli, ["schema"], catch_exceptions=False)
    schema = json.loads(result.output)
    assert schema["title"] == "Episode"
    assert {"instruction", "goal", "plan", "subgoals", "objects"} <= set(schema["properties"])
