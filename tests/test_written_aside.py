"""One "write aside, then rename" protocol for every writer: whole files or none, the temporary gone either way."""

from __future__ import annotations

import errno
import os
from pathlib import Path

import pytest

from langbench.errors import LangbenchError
from langbench.files import atomic_write, written_aside


def test_a_path_writer_writes_a_sibling_with_the_target_suffix_then_renames(tmp_path: Path) -> None:
    target = tmp_path / "figure.png"
    target.write_bytes(b"old")
    with written_aside(target) as temporary:
        assert temporary.parent == tmp_path and temporary.suffix == ".png" and temporary.name.startswith(".")
        temporary.write_bytes(b"new")
        assert target.read_bytes() == b"old"  # a reader still sees the whole old file
    assert target.read_bytes() == b"new"
    assert sorted(path.name for path in tmp_path.iterdir()) == ["figure.png"]


def test_a_writer_that_fails_leaves_the_old_file_and_no_temporary(tmp_path: Path) -> None:
    target = tmp_path / "run.json"
    target.write_bytes(b"old")
    with pytest.raises(ValueError), written_aside(target) as temporary:
        temporary.write_bytes(b"half")
        raise ValueError("the writer broke")
    assert target.read_bytes() == b"old"
    assert sorted(path.name for path in tmp_path.iterdir()) == ["run.json"]


def test_a_full_disk_is_a_langbench_error_naming_the_target(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def full(fd: int) -> None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(LangbenchError, match="No space left on device") as caught:
        atomic_write(tmp_path / "a.jsonl.gz", b"data")
    assert caught.value.where == str(tmp_path / "a.jsonl.gz")
    assert list(tmp_path.iterdir()) == []
