"""make install and make demo end with the advice the README gives: how to put the virtual env on PATH."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("target", ["install", "demo"])
def test_make_ends_with_the_readme_path_advice(target: str, tmp_path: Path) -> None:
    assert shutil.which("make"), "make builds the environment the README starts from"
    venv = tmp_path / "venv"  # never built: -n only prints what make would run
    printed = subprocess.run(["make", "-n", "-s", "-C", str(ROOT), target, f"VENV={venv}"], capture_output=True, text=True,
                             check=True).stdout.splitlines()
    assert any(line.endswith("pip install --quiet -e '.[test,ray,planners,llm,export,learn]'") for line in printed)
    assert printed[-1].startswith(f'echo "Put it there for this shell:  source {venv}/bin/activate')
    assert "with every extra (test,ray,planners,llm,export,learn)" in printed[-2]
    readme = (ROOT / "README.md").read_text()
    assert "source .venv/bin/activate" in readme and "every extra: `test`, `ray`, `planners`, `llm`, `export` and `learn`" in readme
