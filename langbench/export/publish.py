"""Export a generated dataset for publishing: Parquet per split, a dataset card, Croissant metadata.

Everything is written into a staging directory beside OUT first and the Croissant file is checked
by mlcroissant there; only then are the files moved into OUT (`files.output_directory`): those of a
previous export are replaced, anything else there (.git, .gitattributes, a user's files) is kept.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable
from dataclasses import dataclass
from datetime import date
from pathlib import Path
from typing import Any

from langbench import __version__
from langbench.episodes import read_manifest, read_shard
from langbench.episodes.discovery import split_directories
from langbench.episodes.names import parquet_name
from langbench.episodes.shards import sha256_file
from langbench.errors import ShardError
from langbench.episodes.card import CARD_FILE, MANIFEST_FILE, ExportedSplit, ExportMetadata
from langbench.export.croissant import CROISSANT_FILE, check_croissant, croissant_metadata
from langbench.export.dataset_card import DEFAULT_CITATION, DEFAULT_NAME, DESCRIPTION, PAPER_BIBTEX, build_card
from langbench.episodes.parquet import write_parquet
from langbench.files import atomic_write, output_directory
from langbench.episodes.splits import train_splits

LICENSE_URLS = {
    "mit": "https://spdx.org/licenses/MIT.html",
    "apache-2.0": "https://spdx.org/licenses/Apache-2.0.html",
    "cc-by-4.0": "https://spdx.org/licenses/CC-BY-4.0.html",
    "cc-by-sa-4.0": "https://spdx.org/licenses/CC-BY-SA-4.0.html",
    "cc-by-nc-4.0": "https://spdx.org/licenses/CC-BY-NC-4.0.html",
    "cc0-1.0": "https://spdx.org/licenses/CC0-1.0.html",
}
FILE_FORMATS = ("parquet",)  # what --format may choose; the card, croissant.json and every reader expect Parquet


@dataclass(frozen=True)
class ExportResult:
    """What an export wrote, for the command's one-line summary."""

    out: Path
    episodes: dict[str, int]  # split -> episodes
    files: int
    bytes: int


def _export_split(source: Path, target: Path, progress: Callable[[int], None]) -> ExportedSplit:
    manifest = read_manifest(source)
    target.mkdir()
    files = []
    for shard in manifest.shards:
        path = source / shard.file
        if not path.is_file() or sha256_file(path) != shard.sha256:
            raise ShardError("missing, or sha256 differs from the manifest: run langbench validate", path)
        episodes = list(read_shard(path))
        if len(episodes) != shard.episodes:
            raise ShardError(f"{len(episodes)} episodes, manifest says {shard.episodes}", path)
        files.append(write_parquet(target / parquet_name(shard.file), episodes))
        progress(len(episodes))
    return ExportedSplit(
        episodes=manifest.episodes, langbench_version=manifest.langbench_version, seed=manifest.seed,
        template_digest=manifest.template_digest, catalogue_digest=manifest.catalogue_digest,
        meshes_digest=manifest.meshes_digest, shard_size=manifest.shard_size, rejections=manifest.rejections,
        mix=manifest.mix, files=files, source_sha256=[shard.sha256 for shard in manifest.shards],
    )


def export_dataset(source: Path, out: Path, license_id: str = "mit", name: str | None = None,
                   progress: Callable[[int], None] = lambda _: None, date_published: str | None = None,
                   citation: str | None = None, statistics: Callable[[], dict[str, dict[str, Any]]] | None = None,
                   file_format: str = "parquet") -> ExportResult:
    """Export every split under SOURCE (or the one split SOURCE is) to OUT as Parquet + README.md + croissant.json.

    `date_published` (YYYY-MM-DD) goes into croissant.json; left out, the export depends on its input alone.
    `citation` (BibTeX) replaces the default one (the paper and this tool) in the card and croissant.json's citeAs.
    `statistics` returns `langbench stats --json`'s `splits` of SOURCE (called once its shards are checked); its
    columns join the card's table of splits. The caller passes it, as stats sits above this package's readers.
    `file_format` is the format of the episode files, one of FILE_FORMATS.
    """
    if file_format not in FILE_FORMATS:
        raise ShardError(f"--format: {file_format!r} is not a format export writes; it writes {', '.join(FILE_FORMATS)}")
    if license_id not in LICENSE_URLS:
        raise ShardError(f"unknown license {license_id!r}; known: {', '.join(LICENSE_URLS)}")
    if citation is not None and not citation.lstrip().startswith("@"):
        raise ShardError("--citation: not BibTeX (it should start with an @entry{...})")
    if date_published is not None:
        try:
            date.fromisoformat(date_published)
        except ValueError:
            raise ShardError(f"--date: {date_published!r} is not a YYYY-MM-DD date") from None
    splits = split_directories(source, first=train_splits())
    action_spaces = {tuple(read_manifest(path).action_space) for path in splits.values()}
    if len(action_spaces) != 1:
        raise ShardError("the splits disagree on the action space; export them one at a time", source)
    name = name or DEFAULT_NAME
    with output_directory(out, "export") as staging:
        exported = {split: _export_split(path, staging / split, progress) for split, path in splits.items()}
        metadata = ExportMetadata(exported_by=__version__, action_space=list(action_spaces.pop()), splits=exported)
        manifest = metadata.model_dump_json(indent=2).encode() + b"\n"
        atomic_write(staging / MANIFEST_FILE, manifest)
        first = next(iter(splits.values()))
        example = next(read_shard(first / read_manifest(first).shards[0].file))
        card = build_card(name, license_id, metadata, hashlib.sha256(manifest).hexdigest(), example,
                          statistics() if statistics else None, citation or DEFAULT_CITATION, out.name)
        atomic_write(staging / CARD_FILE, str(card).encode())
        croissant = croissant_metadata(name, DESCRIPTION, __version__, LICENSE_URLS[license_id], citation or PAPER_BIBTEX,
                                       {split: entry.episodes for split, entry in exported.items()}, date_published)
        atomic_write(staging / CROISSANT_FILE, json.dumps(croissant, indent=2).encode() + b"\n")
        check_croissant(staging / CROISSANT_FILE)
    files = [info for entry in exported.values() for info in entry.files]
    return ExportResult(out, {split: entry.episodes for split, entry in exported.items()}, len(files),
                        sum(info.bytes for info in files))
