"""Where the packaged templates and catalogue live, in a wheel or in the repository checkout."""

from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def resource_dir(name: str) -> Path:
    """The directory `templates` or `data`: bundled in the wheel, else at the repository top level."""
    for candidate in (_PACKAGE / "_bundled" / name, _PACKAGE.parent / name):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(f"langbench resource directory {name!r} is missing from {_PACKAGE}")


def data_file(name: str) -> Path:
    """A file of the packaged data directory (catalogue, splits)."""
    return resource_dir("data") / name


def templates_dir() -> Path:
    """The packaged template library."""
    return resource_dir("templates")
