"""Readers with bounds, imports that end, and validate's OK only when it is (issue 25, items 4 and 5).

A FIFO or a /dev/zero symlink in place of a shard, a shard that inflates to a 1 GiB line, hostile
release pickles, split names that escape --out, a dataset root with an unfinished split, instructions
the env cannot observe, a run whose settings file is gone, a worker killed as the OOM killer does.
Each is built small: the FIFO is never written, the 1 GiB line is 1,024 copies of one 1 KB gzip member.
"""

from __future__ import annotations

import gzip
import hashlib
import json
import os
import pickle
import shutil
import signal
import struct
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import orjson
import pytest
from click.testing import CliRunner, Result

from langbench.cli import cli
from langbench.episodes import read_manifest, write_manifest
from langbench.episodes.shards import MAX_LINE_BYTES
from tests.importers.release_format import BLACK_TABLE, SINK, ReleaseBuilder, move
from tests.one_line import assert_one_line_error


def run(*args: str) -> Result:
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def validate_failures(directory: Path) -> tuple[int, dict[str, Any]]:
    result = run("validate", str(directory), "--json")
    report = json.loads(result.output)
    return result.exit_code, {name: tally["examples"] for name, tally in report["checks"].items() if tally["failed"]}


@pytest.fixture()
def split(small_train: Path, tmp_path: Path) -> Path:
    copy = tmp_path / "data" / "train"
    shutil.copytree(small_train, copy)
    return copy


def first_shard(directory: Path) -> Path:
    return directory / read_manifest(directory).shards[0].file


# --- 4. Only regular files are read; lines and memory have bounds ---------------------------------------------


class FifoWatch:
    """A FIFO in place of a file, and whether any reader ever opened it (a writer thread waits for one)."""

    def __init__(self, path: Path) -> None:
        path.unlink()
        os.mkfifo(path)
        self.path, self.opened = path, threading.Event()
        self.thread = threading.Thread(target=self._write_nothing, daemon=True)
        self.thread.start()

    def _write_nothing(self) -> None:
        descriptor = os.open(self.path, os.O_WRONLY)  # blocks until some reader opens the FIFO
        self.opened.set()
        os.close(descriptor)  # the reader then sees end of file instead of hanging

    def release(self) -> bool:
        """Unblock the writer if no reader came; whether one did."""
        opened = self.opened.is_set()
        if not opened:
            os.close(os.open(self.path, os.O_RDONLY | os.O_NONBLOCK))
        self.thread.join()
        return opened


@pytest.fixture()
def fifo_shard(split: Path) -> Iterator[FifoWatch]:
    watch = FifoWatch(first_shard(split))
    yield watch
    assert not watch.release(), "a reader opened the FIFO"


def test_a_fifo_in_place_of_a_shard_is_refused_unopened(split: Path, fifo_shard: FifoWatch) -> None:
    code, failures = validate_failures(split)
    assert code == 1 and any("is a FIFO, not a regular file" in example for example in failures["checksum"])
    assert "is a FIFO, not a regular file" in assert_one_line_error(run("stats", str(split)))
    assert "is a FIFO, not a regular file" in assert_one_line_error(run("evaluate", "--agent", "random", "--data", str(split)))
    assert "is a FIFO, not a regular file" in assert_one_line_error(run("stats", str(split), "--no-verify"))


def test_a_fifo_in_place_of_the_manifest_is_never_read(split: Path) -> None:
    watch = FifoWatch(split / "manifest.json")
    try:
        assert "no manifest.json" in assert_one_line_error(run("validate", str(split)))
        assert "no manifest.json" in assert_one_line_error(run("stats", str(split)))
    finally:
        assert not watch.release()


def test_a_shard_symlinked_to_dev_zero_is_refused(split: Path) -> None:
    shard = first_shard(split)
    shard.unlink()
    shard.symlink_to("/dev/zero")
    code, failures = validate_failures(split)
    assert code == 1 and any("is a character device" in example for example in failures["checksum"])
    assert "is a character device" in assert_one_line_error(run("stats", str(split)))
    assert "is a character device" in assert_one_line_error(run("stats", str(split), "--no-verify"))
    assert "is a character device" in assert_one_line_error(run("evaluate", "--agent", "random", "--data", str(split)))


def gigabyte_line_shard(directory: Path) -> Path:
    """Shard 0 replaced by 1 KB of gzip that inflates to a 1 GiB line, its manifest entry made to agree."""
    member = gzip.compress(b"x" * (1 << 20), mtime=0)
    shard = first_shard(directory)
    shard.write_bytes(member * 1024)
    manifest = read_manifest(directory)
    manifest.shards[0].sha256, manifest.shards[0].bytes = hashlib.sha256(shard.read_bytes()).hexdigest(), shard.stat().st_size
    write_manifest(directory, manifest)
    return shard


def test_a_shard_holding_a_gigabyte_line_is_refused_at_the_line_limit(split: Path) -> None:
    shard = gigabyte_line_shard(split)
    code, failures = validate_failures(split)
    assert code == 1 and any(f"{shard}:1" in e and f"longer than {MAX_LINE_BYTES:,} bytes" in e for e in failures["schema"])
    assert f"{shard.name}:1: a line longer than" in assert_one_line_error(run("stats", str(split)))
    assert f"{shard.name}:1: a line longer than" in assert_one_line_error(run("evaluate", "--agent", "random", "--data", str(split)))


def test_a_shard_larger_than_its_manifest_says_is_not_read_in_full(split: Path) -> None:
    shard = first_shard(split)
    with open(shard, "r+b") as handle:
        handle.truncate(1 << 40)  # a sparse terabyte: costs no disk, would cost hours to hash
    code, failures = validate_failures(split)
    assert code == 1 and any("1,099,511,627,776 bytes, the manifest says" in e for e in failures["checksum"])
    assert "larger than" in assert_one_line_error(run("stats", str(split)))


# --- 4. import-llarp ends on every pickle, without a traceback ------------------------------------------------


def release(path: Path, **episode_changes: Any) -> Path:
    builder = ReleaseBuilder()
    move(builder, "024_bowl.object_config.json", "024_bowl_:0000", "bowl", BLACK_TABLE, SINK)
    transforms = np.stack(builder.transforms)
    nan = episode_changes.pop("nan_transform", False)
    if nan:
        transforms[0, 0, 3] = np.nan
    data = {"all_eps": [{**builder.episodes[0], **episode_changes}], "idx_to_name": builder.names, "all_transforms": transforms}
    path.write_bytes(pickle.dumps(data, protocol=4))
    return path


def shared_references(levels: int = 30) -> list[Any]:
    nested: list[Any] = []
    for _ in range(levels):
        nested = [nested] * 10
    return nested


def _text(value: str) -> bytes:
    return b"X" + struct.pack("<I", len(value)) + value.encode()  # BINUNICODE


def deep_goal_release(path: Path, depth: int) -> Path:
    """A release file whose goal is {"expr_type": "AND", "sub_exprs": [...]} nested `depth` deep, written as opcodes.

    pickle.dumps itself would recurse once per level; the unpickler does not, so a user's file can hold it.
    """
    release(path, goal_preds="__DEEP__")
    data = pickle.dumps(pickle.loads(path.read_bytes()), protocol=2)  # no frames, so opcodes can be spliced in
    level = b"}(" + _text("expr_type") + _text("AND") + _text("sub_exprs") + b"]("
    path.write_bytes(data.replace(_text("__DEEP__"), level * depth + _text("on_top(X, sink)") + b"eu" * depth, 1))
    return path


@pytest.mark.parametrize(("changes", "says"), [
    ({"goal_preds": shared_references()}, "more than 2,000,000 items counted per reference"),
    ({"instruction": shared_references()}, "more than 2,000,000 items counted per reference"),
    ({"rigid_objs": [[float("inf"), 0]]}, "OverflowError"),
    ({"nan_transform": True}, "a transform holds NaN or infinity"),
    ({"instruction": 7}, "instruction is int, not a string"),
])
def test_a_hostile_release_file_is_one_line(tmp_path: Path, changes: dict[str, Any], says: str) -> None:
    path = release(tmp_path / "new_scenes.pickle", **changes)
    line = assert_one_line_error(run("import-llarp", str(path), "--out", str(tmp_path / "out")))
    assert says in line and "new_scenes.pickle" in line
    assert not (tmp_path / "out" / "new_scenes").exists()


def test_a_goal_nested_5000_deep_is_one_line(tmp_path: Path) -> None:
    path = deep_goal_release(tmp_path / "new_scenes.pickle", 5000)
    line = assert_one_line_error(run("import-llarp", str(path), "--out", str(tmp_path / "out")))
    assert "nests deeper than 64 levels" in line and "new_scenes.pickle" in line
    shallow = deep_goal_release(tmp_path / "new_scenes.pickle", 2)  # the same construction, shallow, reaches the converter
    assert "episode 0: goal names 'X'" in assert_one_line_error(run("import-llarp", str(shallow), "--out", str(tmp_path / "out")))


def test_an_unknown_codec_in_a_pickle_is_one_line(tmp_path: Path) -> None:
    path = tmp_path / "new_scenes.pickle"
    path.write_bytes(b"\x80\x02c_codecs\nencode\nX\x03\x00\x00\x00abcX\x0b\x00\x00\x00no-such-enc\x86R.")
    assert "not a readable pickle (LookupError: unknown encoding: no-such-enc)" in assert_one_line_error(
        run("import-llarp", str(path), "--out", str(tmp_path / "out")))


def test_a_pickle_that_contains_itself_is_one_line(tmp_path: Path) -> None:
    loop: list[Any] = []
    loop.append(loop)
    path = tmp_path / "new_scenes.pickle"
    path.write_bytes(pickle.dumps({"all_eps": loop, "idx_to_name": {}, "all_transforms": []}))
    assert "contains itself" in assert_one_line_error(run("import-llarp", str(path), "--out", str(tmp_path / "out")))


@pytest.mark.parametrize("name", ["../../esc", "/abs/dir", "all", "a b"])
def test_import_llarp_split_names_follow_the_split_name_rule(tmp_path: Path, name: str) -> None:
    path = release(tmp_path / "new_scenes.pickle")
    out = tmp_path / "deep" / "er" / "out"
    line = assert_one_line_error(run("import-llarp", str(path), "--out", str(out), "--split", name))
    assert "--split" in line and repr(name) in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["new_scenes.pickle"]


# --- 5. validate says OK only when it is ----------------------------------------------------------------------


def test_validate_fails_a_root_whose_split_directory_has_shards_but_no_manifest(split: Path) -> None:
    unfinished = shutil.copytree(split, split.parent / "rephrasing")
    (unfinished / "manifest.json").unlink()
    code, failures = validate_failures(split.parent)
    assert code == 1 and failures["split_directory"] == ["rephrasing: holds shards but no manifest.json (an interrupted generate? rerun it to finish)"]
    assert run("validate", str(split.parent)).output.strip().endswith("episodes checked") and "FAILED" in run("validate", str(split.parent)).output


def rewrite_instruction(directory: Path, instruction: str) -> None:
    shard = first_shard(directory)
    records = [orjson.loads(line) for line in gzip.decompress(shard.read_bytes()).splitlines()]
    records[0]["instruction"] = instruction
    shard.write_bytes(gzip.compress(b"".join(orjson.dumps(r, option=orjson.OPT_SORT_KEYS) + b"\n" for r in records), mtime=0))
    manifest = read_manifest(directory)
    manifest.shards[0].sha256, manifest.shards[0].bytes = hashlib.sha256(shard.read_bytes()).hexdigest(), shard.stat().st_size
    write_manifest(directory, manifest)


@pytest.mark.parametrize(("instruction", "says"), [
    ("Put the apple away. " * 130, "instruction has 2,600 characters, more than 1,024"),
    ("Put the apple\x07 in the sink.", "instruction holds '\\x07'"),
    ("Put the apple\nin the sink.", "instruction holds '\\n'"),
])
def test_validate_and_evaluate_share_one_rule_for_instructions(split: Path, instruction: str, says: str) -> None:
    rewrite_instruction(split, instruction)
    code, failures = validate_failures(split)
    assert code == 1 and any(says in example for example in failures["instruction"])
    assert says in assert_one_line_error(run("evaluate", "--agent", "random", "--data", str(split)))


def test_a_split_named_all_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "splits.yaml"
    path.write_text("splits:\n  all:\n    datasets: [rephrasing]\n")
    line = assert_one_line_error(run("generate", "--split", "all", "--num-episodes", "1", "--splits-file", str(path), "--out", str(tmp_path / "o")))
    assert "'all' is reserved" in line and str(path) in line
    assert not (tmp_path / "o").exists()


def test_generate_without_its_settings_file_refuses_another_seed(tmp_path: Path) -> None:
    out = tmp_path / "o"
    assert run("generate", "--split", "rephrasing", "--num-episodes", "1", "--out", str(out), "--workers", "1").exit_code == 0
    before = {p.name: p.read_bytes() for p in (out / "rephrasing").iterdir()}
    (out / "rephrasing" / ".langbench-run.json").unlink()
    line = assert_one_line_error(run("generate", "--split", "rephrasing", "--num-episodes", "1", "--out", str(out), "--seed", "9", "--workers", "1"))
    assert "holds shards but no .langbench-run.json" in line
    assert {p.name: p.read_bytes() for p in (out / "rephrasing").iterdir()} == {k: v for k, v in before.items() if k != ".langbench-run.json"}


def make_shard_killed_once(job: Any) -> Any:
    """The real shard function, except that the worker building shard 1 dies as the OOM killer kills (SIGKILL)."""
    from langbench.pipeline.shard import make_shard

    if job.index == 1:
        os.kill(os.getpid(), signal.SIGKILL)
    return make_shard(job)


def test_a_killed_worker_ends_in_one_line_and_the_run_resumes(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import langbench.pipeline.generate as generate

    out = tmp_path / "o"
    command = ("generate", "--split", "rephrasing", "--num-episodes", "2", "--shard-size", "1", "--out", str(out), "--workers", "2")
    monkeypatch.setattr(generate, "make_shard", make_shard_killed_once)
    line = assert_one_line_error(run(*command))
    assert "a worker process died" in line and "rerun the same command to resume" in line
    assert not (out / "rephrasing" / "manifest.json").exists()
    monkeypatch.undo()
    result = run(*command)
    assert result.exit_code == 0, result.output
    assert run("validate", str(out / "rephrasing")).exit_code == 0
