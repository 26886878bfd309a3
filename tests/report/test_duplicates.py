"""A trajectories.jsonl that repeats a play (split, episode, repeat) is refused in one line (issue 33, item 9).

Counted as it stands, 20 records repeated 250 times would be reported as 5,000 episodes; every reader of a
run log (report, compare, the resume of evaluate) refuses the second copy, naming the file and its line.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner

from langbench.cli import cli
from langbench.runs.runlog import TRAJECTORIES, read_records
from langbench.errors import LangbenchError
from tests.one_line import assert_one_line_error


def repeated_log(run: Path, copy: Path, times: int) -> int:
    """A copy of the run whose log holds each record `times` times; returns the line of the first repeat."""
    shutil.copytree(run, copy)
    lines = (copy / TRAJECTORIES).read_text().splitlines(keepends=True)
    (copy / TRAJECTORIES).write_text("".join(lines * times))
    return len(lines) + 1


def test_every_reader_of_a_run_log_refuses_a_repeated_play(runs: dict[str, Path], small_train: Path, tmp_path: Path) -> None:
    line = repeated_log(runs["oracle"], tmp_path / "oracle", 250)
    where = f"{TRAJECTORIES}:{line}"
    with pytest.raises(LangbenchError, match=rf"{where}: repeats the record of split train, episode train-\d{{5}}-\d{{5}}, repeat 0"):
        read_records(tmp_path / "oracle")
    invoke = CliRunner().invoke
    assert_one_line_error(invoke(cli, ["report", str(tmp_path / "oracle"), "--out", str(tmp_path / "site"), "--data", str(small_train)],
                                 catch_exceptions=False), where, "repeats the record")
    assert not (tmp_path / "site").exists()
    assert_one_line_error(invoke(cli, ["compare", str(tmp_path / "oracle"), str(runs["explorer"])], catch_exceptions=False), where)
    resumed = invoke(cli, ["evaluate", "--agent", "oracle", "--data", str(small_train), "--log-dir", str(tmp_path / "oracle")],
                     catch_exceptions=False)
    assert_one_line_error(resumed, where)


def test_the_same_episode_in_another_repeat_is_not_a_repeat(runs: dict[str, Path], tmp_path: Path) -> None:
    shutil.copytree(runs["oracle"], tmp_path / "oracle")
    lines = (tmp_path / "oracle" / TRAJECTORIES).read_text().splitlines(keepends=True)
    again = lines[0].replace('"repeat":0', '"repeat":1') if '"repeat":0' in lines[0] else lines[0].replace('"split"', '"repeat":1,"split"', 1)
    (tmp_path / "oracle" / TRAJECTORIES).write_text("".join(lines) + again)
    records = read_records(tmp_path / "oracle")
    assert len(records) == len(lines) + 1 and records[-1].repeat == 1 and records[-1].episode_id == records[0].episode_id
