"""The base install does not grow: without the export extra, generated data validates and plays, export says what to install."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from langbench.cli import cli

EXTRA_MODULES = ("pyarrow", "mlcroissant", "datasets")


def test_validate_and_env_read_jsonl_without_the_export_extra(source_root: Path) -> None:
    code = (
        "import sys\n"
        f"for name in {EXTRA_MODULES!r}: sys.modules[name] = None\n"
        "from pathlib import Path\n"
        "from langbench.validate import validate_dataset\n"
        "from langbench.env.dataset import load_episodes\n"
        f"root = Path({str(source_root)!r})\n"
        "assert validate_dataset(root).ok\n"
        "print(len(load_episodes(root)))\n"
    )
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2])}
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=False)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "10"


def test_export_without_the_extra_names_what_to_install(source_root: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    for name in list(sys.modules):
        if name.split(".")[0] == "pyarrow" or name.startswith(("langbench.export.publish", "langbench.episodes.parquet", "langbench.episodes.arrow")):
            monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "pyarrow", None)
    result = CliRunner().invoke(cli, ["export", str(source_root), "--out", str(tmp_path / "out")], catch_exceptions=False)
    assert result.exit_code == 2 and "export needs pip install 'langbench-rearrangement[export]' (pyarrow is missing)" in result.output
    assert not (tmp_path / "out").exists()
