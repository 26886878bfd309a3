"""What `langbench train` and `evaluate --agent learned` refuse: one line, exit 2, and no run directory left behind."""

from __future__ import annotations

import gzip
import json
import os
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner, Result

from langbench.cli import cli
from langbench.pipeline.generate import GenerateSettings, generate_split
from langbench.episodes.splits import load_splits
from tests.one_line import assert_one_line_error


def run(*args: object) -> Result:
    return CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)


@pytest.fixture(autouse=True)
def private_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))


def nothing_written(out: Path) -> bool:
    return not out.exists() and not any(p.name.startswith(f".{out.name}") for p in out.parent.iterdir())


def test_a_data_directory_without_a_train_split(tmp_path: Path) -> None:
    root = tmp_path / "eval_only"
    generate_split(GenerateSettings(load_splits()["new_scenes"], episodes=3, seed=0, workers=1, shard_size=3), root / "new_scenes")
    out = tmp_path / "run"
    assert_one_line_error(run("train", "--algo", "bc", "--data", root, "--out", out, "--workers", 1), "no train split", "new_scenes")
    assert nothing_written(out)


def test_a_text_encoder_that_is_not_reachable(learn_root: Path, tmp_path: Path) -> None:
    out = tmp_path / "run"
    assert_one_line_error(run("train", "--algo", "bc", "--data", learn_root, "--out", out, "--episodes", 20, "--workers", 1,
                       "--text-encoder", "hf:nobody/no-such-encoder"), "hf:nobody/no-such-encoder", "nothing is downloaded")
    assert_one_line_error(run("train", "--algo", "bc", "--data", learn_root, "--out", out, "--text-encoder", "bert"), "--text-encoder")
    assert nothing_written(out)


def _tampered(bc_run: Path, tmp_path: Path, key: str, value: object) -> Path:
    copy = tmp_path / f"tampered_{key}"
    shutil.copytree(bc_run, copy)
    config = json.loads((copy / "config.json").read_text())
    config[key] = value(config[key]) if callable(value) else value
    (copy / "config.json").write_text(json.dumps(config))
    return copy


def test_a_checkpoint_of_another_action_space_or_version(learn_root: Path, bc_run: Path, tmp_path: Path) -> None:
    other_space = _tampered(bc_run, tmp_path, "action_names", lambda names: [*names[:-1], "nav(attic)", names[-1]])
    other_version = _tampered(bc_run, tmp_path, "version", "0.0.1")
    old_policy = _tampered(bc_run, tmp_path, "policy", lambda policy: {k: v for k, v in policy.items() if k not in ("architecture", "memory", "core")})
    for checkpoint, needle in ((other_space, "another action space"), (other_version, "langbench 0.0.1"), (old_policy, "old feed-forward policy")):
        assert_one_line_error(run("evaluate", "--agent", "learned", "--checkpoint", checkpoint, "--data", learn_root, "--max-episodes", 1), needle)
        out = tmp_path / f"from_{checkpoint.name}"
        assert_one_line_error(run("train", "--algo", "dagger", "--data", learn_root, "--out", out, "--init", checkpoint, "--steps", 64), needle)
        assert nothing_written(out)
    assert_one_line_error(run("evaluate", "--agent", "learned", "--data", learn_root), "--checkpoint")
    assert_one_line_error(run("evaluate", "--agent", "random", "--checkpoint", bc_run, "--data", learn_root), "--agent learned")


def test_a_budget_below_one(learn_root: Path, tmp_path: Path) -> None:
    out = tmp_path / "run"
    assert_one_line_error(run("train", "--algo", "bc", "--data", learn_root, "--out", out, "--epochs", 0, "--workers", 1), "--epochs 0")
    assert_one_line_error(run("train", "--algo", "dagger", "--data", learn_root, "--out", out, "--epochs", 0), "--epochs (DAgger rounds) 0")
    assert nothing_written(out)


def test_a_run_directory_asked_for_other_settings_or_an_unrelated_directory(learn_root: Path, bc_run: Path, tmp_path: Path) -> None:
    copy = tmp_path / "copy"
    shutil.copytree(bc_run, copy)
    before = (copy / "checkpoint.safetensors").read_bytes()
    assert_one_line_error(run("train", "--algo", "bc", "--data", learn_root, "--out", copy, "--seed", 9, "--epochs", 41, "--workers", 1), "another seed")
    assert (copy / "checkpoint.safetensors").read_bytes() == before
    unrelated = tmp_path / "notes"
    unrelated.mkdir()
    (unrelated / "todo.txt").write_text("keep me")
    assert_one_line_error(run("train", "--algo", "bc", "--data", learn_root, "--out", unrelated, "--workers", 1), "not a run directory")
    assert (unrelated / "todo.txt").read_text() == "keep me"


def test_train_and_evaluate_through_the_cli(learn_root: Path, bc_run: Path, tmp_path: Path) -> None:
    out = tmp_path / "cli_run"
    result = run("train", "--algo", "bc", "--data", learn_root / "train", "--out", out, "--episodes", 30, "--epochs", 2, "--workers", 2, "--json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.output)["last"]["epoch"] == "2"
    result = run("evaluate", "--agent", "learned", "--checkpoint", bc_run, "--data", learn_root, "--max-episodes", 5, "--json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.output)["splits"]["train"]["episodes"] == 5


def test_an_out_under_a_file(learn_root: Path, tmp_path: Path) -> None:
    (tmp_path / "a_file").write_text("not a directory")
    for out in (tmp_path / "a_file" / "run", tmp_path / "a_file" / "deeper" / "run"):
        assert_one_line_error(run("train", "--algo", "bc", "--data", learn_root, "--out", out, "--workers", 1), "a_file", "not a directory")
    assert (tmp_path / "a_file").read_text() == "not a directory"


def test_a_second_train_into_the_same_out_is_refused_while_one_runs(learn_root: Path, bc_run: Path, tmp_path: Path) -> None:
    from langbench.files import writer_lock

    out = tmp_path / "run"
    with writer_lock(tmp_path / ".run.lock", "train"):  # what the first train holds while it runs
        assert_one_line_error(run("train", "--algo", "bc", "--data", learn_root, "--out", out, "--episodes", 20, "--workers", 1),
                              f"another langbench train (pid {os.getpid()})", ".run.lock")
    assert not out.exists()
    (tmp_path / ".run.lock").write_text("999999999")  # the lock of a killed train is taken over
    result = run("train", "--algo", "bc", "--data", learn_root, "--out", out, "--episodes", 20, "--epochs", 1, "--workers", 1)
    assert result.exit_code == 0, result.output
    assert not (tmp_path / ".run.lock").exists()


def test_a_stored_plan_with_an_unknown_skill(learn_root: Path, tmp_path: Path) -> None:
    from langbench.episodes import read_manifest, write_manifest
    from langbench.episodes.shards import sha256_file

    root = tmp_path / "data"
    shutil.copytree(learn_root, root)
    manifest = read_manifest(root / "train")
    shard = root / "train" / manifest.shards[0].file
    lines = gzip.decompress(shard.read_bytes()).splitlines(keepends=True)
    episode = json.loads(lines[3])
    episode["plan"][0] = "teleport(sofa)"
    lines[3] = json.dumps(episode, sort_keys=True).encode() + b"\n"
    shard.write_bytes(gzip.compress(b"".join(lines), mtime=0))
    manifest.shards[0].sha256, manifest.shards[0].bytes = sha256_file(shard), shard.stat().st_size
    write_manifest(root / "train", manifest)
    out = tmp_path / "run"
    for workers in (1, 2):
        assert_one_line_error(run("train", "--algo", "bc", "--data", root, "--out", out, "--episodes", 20, "--workers", workers),
                              episode["episode_id"], "'teleport(sofa)', not a skill")
    assert nothing_written(out)


@pytest.mark.parametrize("field, value", [("embed", -1), ("hidden", 10**9), ("head", 0), ("instruction_length", 2**40),
                                          ("learning_rate", float("nan")), ("learning_rate", -0.1), ("embed", True)])
def test_absurd_or_negative_sizes_in_config_json(learn_root: Path, bc_run: Path, tmp_path: Path, field: str, value: object) -> None:
    copy = _tampered(bc_run, tmp_path, "policy", lambda policy: {**policy, field: value})
    assert_one_line_error(run("evaluate", "--agent", "learned", "--checkpoint", copy, "--data", learn_root, "--max-episodes", 1),
                          "config.json", f"policy.{field}")
    out = tmp_path / "from_it"
    assert_one_line_error(run("train", "--algo", "ppo", "--data", learn_root, "--out", out, "--init", copy, "--steps", 64), f"policy.{field}")
    assert nothing_written(out)


@pytest.mark.parametrize("field", ["episodes", "seed"])
def test_negative_counts_in_config_json(learn_root: Path, bc_run: Path, tmp_path: Path, field: str) -> None:
    copy = _tampered(bc_run, tmp_path, field, -5)
    assert_one_line_error(run("evaluate", "--agent", "learned", "--checkpoint", copy, "--data", learn_root, "--max-episodes", 1),
                          "config.json", "must be at least 0")
