"""Helpers shared by the env tests."""

from __future__ import annotations

import json
import shutil
from pathlib import Path


def renamed_copy(split: Path, destination: Path, name: str) -> Path:
    """A copy of a split directory whose manifest calls it `name`."""
    shutil.copytree(split, destination)
    manifest = destination / "manifest.json"
    data = json.loads(manifest.read_text())
    manifest.write_text(json.dumps({**data, "split": name}))
    return destination
