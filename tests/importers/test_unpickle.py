"""The restricted unpickler: release data loads, a pickle that would run code is refused before it runs."""

from __future__ import annotations

import os
import pickle
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from langbench.cli import cli
from langbench.errors import LangbenchError
from langbench.importers import UnsafePickleError, safe_load


class RunsCommand:
    """Unpickling this calls os.system: the attack a pickle file can carry."""

    def __init__(self, command: str) -> None:
        self.command = command

    def __reduce__(self) -> tuple:
        return (os.system, (self.command,))


class CallsEval:
    def __reduce__(self) -> tuple:
        return (eval, ("__import__('os').getpid()",))


def test_numpy_arrays_and_builtins_load(tmp_path: Path) -> None:
    data = {"a": np.arange(6, dtype=np.float32).reshape(2, 3), "s": {1, 2}, "t": (np.int64(3), "x"), "f": np.float64(0.5)}
    path = tmp_path / "ok.pickle"
    for protocol in (2, 4, 5):
        path.write_bytes(pickle.dumps(data, protocol=protocol))
        loaded = safe_load(path)
        assert np.array_equal(loaded["a"], data["a"]) and loaded["a"].dtype == np.float32
        assert loaded["s"] == {1, 2} and loaded["t"] == (3, "x") and loaded["f"] == 0.5


def test_a_pickle_that_runs_a_command_is_refused_and_nothing_runs(tmp_path: Path) -> None:
    marker = tmp_path / "ran"
    path = tmp_path / "evil.pickle"
    path.write_bytes(pickle.dumps({"all_eps": [RunsCommand(f"touch {marker}")]}))
    with pytest.raises(UnsafePickleError) as raised:
        safe_load(path)
    assert "system" in str(raised.value) and str(path) in str(raised.value)
    assert not marker.exists()


def test_eval_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "eval.pickle"
    path.write_bytes(pickle.dumps([CallsEval()]))
    with pytest.raises(UnsafePickleError, match="builtins.eval"):
        safe_load(path)


def test_cli_refuses_a_crafted_pickle_in_one_line(tmp_path: Path) -> None:
    marker = tmp_path / "ran"
    path = tmp_path / "multiple_objects.pickle"
    path.write_bytes(pickle.dumps(RunsCommand(f"touch {marker}")))
    result = CliRunner().invoke(cli, ["import-llarp", str(path), "--out", str(tmp_path / "out")], catch_exceptions=False)
    assert result.exit_code == 2 and "refused to load" in result.output and "Traceback" not in result.output
    assert not marker.exists() and not (tmp_path / "out").exists()


def test_not_a_pickle_is_a_user_error(tmp_path: Path) -> None:
    path = tmp_path / "junk.pickle"
    path.write_bytes(b"this is no pickle")
    with pytest.raises(LangbenchError, match="not a readable pickle"):
        safe_load(path)
