"""What an export records about itself, and reading it back: the card's `langbench` block and the manifest file it names.

The README.md card (built by export/dataset_card.py) has in its YAML header a small `langbench` block
naming `export_manifest.json` and its sha256. That file is the exported dataset's manifest: per split
the generator version, seed, template and catalogue digests, task mix, and every Parquet file's episode
count, size and sha256. `langbench validate`, the other readers and the env read it with `read_card`,
with pyyaml and pydantic alone, so the base install reads exports.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import yaml
from pydantic import BaseModel, ConfigDict, ValidationError

from langbench.episodes.schema import SCHEMA_VERSION, Manifest, ShardInfo, SplitMix
from langbench.errors import ShardError

CARD_FILE = "README.md"
MANIFEST_FILE = "export_manifest.json"
EXPORT_FORMAT = 2  # 1: the whole manifest inline in the card's header


class ExportedSplit(BaseModel):
    """One split as exported: how it was generated and the Parquet files that hold it."""

    model_config = ConfigDict(extra="forbid")

    episodes: int
    langbench_version: str
    seed: int
    template_digest: str
    catalogue_digest: str
    meshes_digest: str | None = None
    shard_size: int
    rejections: dict[str, int]
    mix: SplitMix | None = None  # the task mix the split declares, so validate checks the same policy
    files: list[ShardInfo]  # file names relative to the split directory
    source_sha256: list[str]  # the JSONL shards these files were made from, in order

    def manifest(self, split: str, action_space: list[str]) -> Manifest:
        """The split's manifest as if generated: what validate and the env read."""
        return Manifest(
            schema_version=SCHEMA_VERSION, langbench_version=self.langbench_version, split=split, seed=self.seed,
            episodes=self.episodes, shard_size=self.shard_size, shards=self.files, template_digest=self.template_digest,
            catalogue_digest=self.catalogue_digest, meshes_digest=self.meshes_digest, action_space=action_space,
            rejections=self.rejections, mix=self.mix,
        )


class ExportMetadata(BaseModel):
    """The export's manifest (export_manifest.json): every split as exported."""

    model_config = ConfigDict(extra="forbid")

    export_format: int = EXPORT_FORMAT
    exported_by: str
    episode_schema_version: int = SCHEMA_VERSION
    action_space: list[str]
    splits: dict[str, ExportedSplit]


class CardRecord(BaseModel):
    """The `langbench` block of the card's YAML header: which manifest file belongs to the card."""

    model_config = ConfigDict(extra="forbid")

    export_format: int
    exported_by: str
    manifest: str  # a file name beside the card
    manifest_sha256: str


def read_card(root: Path) -> ExportMetadata | None:
    """The langbench block of ROOT/README.md, or None when ROOT holds no langbench dataset card."""
    path = root / CARD_FILE
    try:
        text = path.read_text(encoding="utf-8")
    except (FileNotFoundError, NotADirectoryError):
        return None
    if not text.startswith("---\n") or "\n---\n" not in text[3:]:
        return None
    try:
        header = yaml.safe_load(text[4:text.index("\n---\n", 3)])
    except yaml.YAMLError as exc:
        raise ShardError(f"the card's YAML header does not parse ({exc})", path) from None
    if not isinstance(header, dict) or "langbench" not in header:
        return None
    block = header["langbench"]
    if not isinstance(block, dict) or block.get("export_format") != EXPORT_FORMAT:
        found = block.get("export_format") if isinstance(block, dict) else block
        raise ShardError(f"langbench.export_format: {found!r}, this version reads {EXPORT_FORMAT}: export the source dataset again, into a new --out", path)
    try:
        record = CardRecord.model_validate(block)
    except ValidationError as exc:
        error = exc.errors()[0]
        raise ShardError(f"langbench.{'.'.join(map(str, error['loc']))}: {error['msg']}", path) from None
    if Path(record.manifest).name != record.manifest:
        raise ShardError(f"langbench.manifest: {record.manifest!r} is not a file name beside the card", path)
    manifest = root / record.manifest
    try:
        data = manifest.read_bytes()
    except FileNotFoundError:
        raise ShardError("the export's manifest, which the card names, is missing", manifest) from None
    if hashlib.sha256(data).hexdigest() != record.manifest_sha256:
        raise ShardError("sha256 differs from the card's manifest_sha256: the manifest is damaged or was edited", manifest)
    try:
        return ExportMetadata.model_validate_json(data)
    except ValidationError as exc:
        error = exc.errors()[0]
        raise ShardError(f"{'.'.join(map(str, error['loc']))}: {error['msg']}", manifest) from None
