"""The name on PyPI is ours: pyproject, every pip line of the README and every hint of the code say the same free name."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

from langbench.errors import DISTRIBUTION, install_hint

ROOT = Path(__file__).resolve().parents[1]


def test_pyproject_declares_the_distribution_the_hints_name() -> None:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["name"] == DISTRIBUTION != "langbench"  # "langbench" on PyPI is an unrelated project
    assert project["scripts"] == {"langbench": "langbench.cli:main"}
    assert install_hint("llm") == f"pip install '{DISTRIBUTION}[llm]'" and "llm" in project["optional-dependencies"]


def test_no_pip_line_installs_the_other_langbench() -> None:
    texts = {path: path.read_text() for path in [ROOT / "README.md", *sorted((ROOT / "langbench").rglob("*.py"))]}
    for path, text in texts.items():
        assert not re.search(r"""['"]langbench\[""", text), f"{path}: names the extras of PyPI's other langbench"
        for line in re.findall(r"pip install [^`\n]*", text):
            if "'" in line and "[" in line and not any(form in line for form in ("-e '.[", ".whl[", "{DISTRIBUTION}")):
                assert f"'{DISTRIBUTION}[" in line, f"{path}: {line}"
