"""Episode ids and split names become path parts of what evaluate and report write (issue 33, item 4).

Every reader holds them to the forms episodes/names.py defines, so an id of "../../x" in a shard or a
trajectory record is refused in one line naming the file and line, and no command writes outside its
output directory.
"""

from __future__ import annotations

import gzip
import json
import shutil
from pathlib import Path

import orjson
import pytest
from click.testing import CliRunner, Result

from langbench.cli import cli
from langbench.runs.runlog import save_frames
from langbench.runs.runlog import TRAJECTORIES
from langbench.episodes import read_manifest, write_manifest
from langbench.episodes.shards import sha256_file
from langbench.errors import LangbenchError
from langbench.files import inside
from tests.one_line import assert_one_line_error

ESCAPES = ["../../../../../../x", "/tmp/x", "train-00000-00001/../../x", "train-00000-00001\n"]


def run(*args: str) -> Result:
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def every_file(root: Path) -> set[Path]:
    return {path for path in root.rglob("*") if path.is_file()}


def with_episode_id(split: Path, copy: Path, episode_id: str, line: int = 2) -> Path:
    """A copy of `split` whose first shard's `line`-th episode has this id, its manifest made to match (so only the id is wrong)."""
    shutil.copytree(split, copy)
    manifest = read_manifest(copy)
    shard = copy / manifest.shards[0].file
    lines = gzip.decompress(shard.read_bytes()).splitlines(keepends=True)
    episode = orjson.loads(lines[line - 1])
    episode["episode_id"] = episode_id
    lines[line - 1] = orjson.dumps(episode, option=orjson.OPT_SORT_KEYS) + b"\n"
    shard.write_bytes(gzip.compress(b"".join(lines), mtime=0))
    manifest.shards[0].sha256, manifest.shards[0].bytes = sha256_file(shard), shard.stat().st_size
    write_manifest(copy, manifest)
    return shard


@pytest.mark.parametrize("episode_id", ESCAPES)
def test_evaluate_refuses_an_escaping_episode_id_naming_shard_and_line(small_train: Path, tmp_path: Path, episode_id: str) -> None:
    shard = with_episode_id(small_train, tmp_path / "data" / "train", episode_id)
    before = every_file(tmp_path)
    log = tmp_path / "out" / "log"
    result = run("evaluate", "--agent", "oracle", "--data", str(tmp_path / "data"), "--log-dir", str(log))
    assert_one_line_error(result, f"{shard.name}:2", "episode_id")
    assert all(log in path.parents for path in every_file(tmp_path) - before)


@pytest.mark.parametrize("field, value", [("episode_id", ESCAPES[0]), ("episode_id", ESCAPES[2]), ("split", "../../x"), ("split", "a/b")])
def test_report_refuses_an_escaping_record_naming_file_and_line(runs: dict[str, Path], small_train: Path, tmp_path: Path,
                                                                field: str, value: str) -> None:
    run_dir = tmp_path / "runs" / "oracle"
    shutil.copytree(runs["oracle"], run_dir)
    lines = (run_dir / TRAJECTORIES).read_text().splitlines()
    record = json.loads(lines[2])
    record[field] = value
    lines[2] = json.dumps(record)
    (run_dir / TRAJECTORIES).write_text("\n".join(lines) + "\n")
    before = every_file(tmp_path)
    out = tmp_path / "deep" / "er" / "site"
    for command in (["report", str(run_dir), "--out", str(out), "--data", str(small_train)], ["compare", str(run_dir), str(runs["explorer"])]):
        assert_one_line_error(run(*command), f"{TRAJECTORIES}:3", field)
    assert every_file(tmp_path) == before and not out.exists()


def test_a_report_of_good_runs_writes_only_under_its_output(runs: dict[str, Path], small_train: Path, tmp_path: Path) -> None:
    out = tmp_path / "a" / "site"
    before = every_file(tmp_path)
    result = run("report", str(runs["oracle"]), str(runs["llm"]), "--out", str(out), "--data", str(small_train))
    assert result.exit_code == 0, result.output
    written = every_file(tmp_path) - before
    assert written and all(out in path.parents for path in written)
    listed = json.loads((out / "report.json").read_text())["files"]
    assert {out / name for name in listed} | {out / "report.json", out / ".langbench-output.json"} == written


def test_evaluate_writes_only_under_its_log_dir(small_train: Path, tmp_path: Path) -> None:
    before = every_file(tmp_path)
    log = tmp_path / "runs" / "log"
    assert run("evaluate", "--agent", "explorer", "--data", str(small_train), "--log-dir", str(log)).exit_code == 0
    written = every_file(tmp_path) - before
    assert {path.name for path in written} == {"run.json", TRAJECTORIES} and all(log in path.parents for path in written)


@pytest.mark.parametrize("split, episode_id", [("train", ESCAPES[0]), ("..", "train-00000-00001"), ("train", "x/../../../y")])
def test_frames_are_never_written_outside_the_log(tmp_path: Path, split: str, episode_id: str) -> None:
    with pytest.raises(LangbenchError, match="outside the output directory"):
        save_frames(tmp_path / "log", split, episode_id, {"f" * 64: b"png"})
    assert every_file(tmp_path) == set()


@pytest.mark.parametrize("relative", ["../x", "a/../../x", "/etc/x", ""])
def test_inside_refuses_a_path_that_leaves_its_root(tmp_path: Path, relative: str) -> None:
    with pytest.raises(LangbenchError, match="outside the output directory"):
        inside(tmp_path, relative)
    assert inside(tmp_path, "episodes/r1/train/train-00000-00001.html") == tmp_path / "episodes/r1/train/train-00000-00001.html"
