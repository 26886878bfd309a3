"""The training step cache is checked, not trusted (issue 33, items 6 and 10).

Labels edited in a cache file were trained on without a word, and a shard truncated after its steps were
cached went unnoticed. Each cache file now holds a digest of its arrays and its key (the shard's sha256, the
version, the encoder's layout), and the shard is checked against its manifest on every run: an edited,
truncated or misplaced cache file is refused by name, and so is a damaged shard.
"""

from __future__ import annotations

import gzip
import shutil
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner, Result

from langbench.cli import cli
from langbench.episodes import read_manifest
from tests.one_line import assert_one_line_error


def train(data: Path, out: Path) -> Result:
    args = ["train", "--algo", "bc", "--data", str(data), "--out", str(out), "--episodes", "20", "--epochs", "1", "--workers", "1"]
    return CliRunner().invoke(cli, args, catch_exceptions=False)


@pytest.fixture()
def cache(replay_cache: Path, bc_run: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A private copy of the session's step cache (filled by bc_run), where train looks for it."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "home"))
    private = tmp_path / "home" / "langbench" / "replay"
    shutil.copytree(replay_cache, private)
    return private


def first_shard_file(cache: Path, root: Path) -> Path:
    sha = read_manifest(root / "train").shards[0].sha256
    return next(cache.glob(f"*{sha[:24]}*.npz"))


def test_a_whole_cache_is_read_and_trains(learn_root: Path, cache: Path, tmp_path: Path) -> None:
    before = {path.name: path.read_bytes() for path in cache.iterdir()}
    assert train(learn_root, tmp_path / "run").exit_code == 0
    assert {path.name: path.read_bytes() for path in cache.iterdir()} == before  # read, not replayed again


def test_edited_labels_in_a_cache_file_are_refused_by_name(learn_root: Path, cache: Path, tmp_path: Path) -> None:
    target = first_shard_file(cache, learn_root)
    with np.load(target) as data:
        arrays = {name: data[name] for name in data.files}
    arrays["label"] = np.roll(arrays["label"], 1)  # every label one step off: the digest stored with them still says the old ones
    with target.open("wb") as stream:
        np.savez(stream, **arrays)
    assert_one_line_error(train(learn_root, tmp_path / "run"), target.name, "digest does not match")
    assert not (tmp_path / "run").exists()


def test_a_truncated_cache_file_is_refused_by_name(learn_root: Path, cache: Path, tmp_path: Path) -> None:
    target = first_shard_file(cache, learn_root)
    target.write_bytes(target.read_bytes()[: target.stat().st_size // 2])
    assert_one_line_error(train(learn_root, tmp_path / "run"), target.name, "not a whole step file")


def test_a_cache_file_under_another_shards_name_is_refused(learn_root: Path, cache: Path, tmp_path: Path) -> None:
    shards = read_manifest(learn_root / "train").shards
    first = first_shard_file(cache, learn_root)
    second = next(cache.glob(f"*{shards[1].sha256[:24]}*.npz"))
    shutil.copyfile(second, first)
    assert_one_line_error(train(learn_root, tmp_path / "run"), first.name, "digest does not match")


def test_a_shard_truncated_after_its_steps_were_cached_is_refused(learn_root: Path, cache: Path, tmp_path: Path) -> None:
    root = tmp_path / "data"
    shutil.copytree(learn_root, root)
    shard = root / "train" / read_manifest(root / "train").shards[0].file
    lines = gzip.decompress(shard.read_bytes()).splitlines(keepends=True)
    shard.write_bytes(gzip.compress(b"".join(lines[:50]), mtime=0))
    assert_one_line_error(train(root, tmp_path / "run"), shard.name, "sha256 differs")
