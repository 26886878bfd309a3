"""The report opened in headless Chromium from the file system: each page renders a picture that is not blank.

Skipped where no Chromium is installed, except under CI (CI=true), which installs Debian's chromium package
and must run it.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from langbench.cli import cli

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--hide-scrollbars")


def screenshot(page: Path, out: Path, size: str = "1280,1600") -> np.ndarray:
    """A PNG of `page` as Chromium draws it (a fresh profile per shot, 120 s at most)."""
    from matplotlib import image

    assert CHROMIUM is not None
    with tempfile.TemporaryDirectory() as profile:
        subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={profile}", f"--window-size={size}", f"--screenshot={out}", page.as_uri()],
                       check=True, capture_output=True, timeout=120)
    return image.imread(out)


@pytest.mark.skipif(CHROMIUM is None and not os.environ.get("CI"), reason="no chromium on this machine (apt-get install chromium)")
def test_the_site_opens_in_chromium(runs: dict[str, Path], tmp_path: Path) -> None:
    site = tmp_path / "site"
    assert CliRunner().invoke(cli, ["report", *map(str, runs.values()), "--out", str(site)]).exit_code == 0
    index = screenshot(site / "index.html", tmp_path / "index.png")
    page = screenshot(next(site.glob("episodes/r1/train/*.html")), tmp_path / "episode.png")
    for picture in (index, page):
        assert picture.shape[0] > 500 and picture.std() > 0.05  # drawn, not a blank or error page
    # the episode page shows the house picture: the floor's beige covers part of it
    floor = np.all(np.abs(page[..., :3] - np.array([0.95, 0.93, 0.88])) < 0.02, axis=-1)
    assert floor.mean() > 0.05
