"""The README.md dataset card: a YAML header the Hugging Face hub reads, then a page for people.

The header declares a `default` config holding every split (so `load_dataset(DIR)` returns them
all) and one config per split (so `load_dataset(DIR, "new_scenes")` loads one), the license, and
a `langbench` block: per split the generator version, seed, template and catalogue digests,
episode count and the sha256 of every Parquet file. That block is the exported dataset's
manifest; `langbench validate` and the env read it back with `read_card`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ConfigDict, ValidationError

from langbench.episodes import Manifest, ShardInfo
from langbench.episodes.schema import SplitMix
from langbench.episodes.schema import SCHEMA_VERSION
from langbench.errors import ShardError

CARD_FILE = "README.md"
EXPORT_FORMAT = 1
LICENSE_URLS = {
    "mit": "https://spdx.org/licenses/MIT.html",
    "apache-2.0": "https://spdx.org/licenses/Apache-2.0.html",
    "cc-by-4.0": "https://spdx.org/licenses/CC-BY-4.0.html",
    "cc-by-sa-4.0": "https://spdx.org/licenses/CC-BY-SA-4.0.html",
    "cc-by-nc-4.0": "https://spdx.org/licenses/CC-BY-NC-4.0.html",
    "cc0-1.0": "https://spdx.org/licenses/CC0-1.0.html",
}
_SIZE_CATEGORIES = ((1_000, "n<1K"), (10_000, "1K<n<10K"), (100_000, "10K<n<100K"), (1_000_000, "100K<n<1M"),
                    (10_000_000, "1M<n<10M"))  # the hub's size_categories labels
_STAT_ROWS = ("episodes", "unique_instructions", "words_mean", "words_median", "words_p95", "tokens_mean",
              "tokens_p95", "vocabulary_size", "objects_mean", "objects_max")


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
    """The `langbench` block of the card's YAML header."""

    model_config = ConfigDict(extra="forbid")

    export_format: int = EXPORT_FORMAT
    exported_by: str
    episode_schema_version: int = SCHEMA_VERSION
    action_space: list[str]
    splits: dict[str, ExportedSplit]


def card_header(name: str, license_id: str, metadata: ExportMetadata) -> dict[str, Any]:
    """The YAML header: Hugging Face hub fields first, then the langbench block."""
    total = sum(split.episodes for split in metadata.splits.values())
    size = next((label for bound, label in _SIZE_CATEGORIES if total < bound), "10M<n<100M")
    data_files = [{"split": split, "path": f"{split}/*.parquet"} for split in metadata.splits]
    configs: list[dict[str, Any]] = [{"config_name": "default", "default": True, "data_files": data_files}]
    configs += [{"config_name": entry["split"], "data_files": [dict(entry)]} for entry in data_files]
    return {
        "pretty_name": name, "license": license_id, "language": ["en"], "task_categories": ["robotics"],
        "tags": ["embodied-ai", "rearrangement", "instruction-following", "planning", "pddl", "synthetic"],
        "size_categories": [size], "configs": configs, "langbench": metadata.model_dump(mode="json"),
    }


def _table(header: list[str], rows: list[list[Any]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return lines + ["| " + " | ".join(str(cell) for cell in row) + " |" for row in rows]


def card_text(name: str, license_id: str, metadata: ExportMetadata, stats: dict[str, Any], stats_lines: list[str]) -> str:
    """The whole README.md: YAML header, how to load it, splits, columns, statistics, checksums."""
    header = yaml.safe_dump(card_header(name, license_id, metadata), sort_keys=False, allow_unicode=True, width=120,
                            default_flow_style=None)
    splits = metadata.splits
    first = next(iter(splits))
    lines = [
        "---", header.rstrip("\n"), "---", "", f"# {name}", "",
        "Language Rearrangement episodes generated by langbench: an English instruction, a house populated",
        "with objects settled by physics, the goal it asks for as a logic tree and PDDL, and an optimal plan",
        "of high-level skills (navigate, pick, place, open, close) checked by a STRIPS planner.",
        "", "## Loading", "", "```python", "from datasets import load_dataset", "",
        "splits = load_dataset(\"PATH_OR_REPO\")  # a DatasetDict with every split",
        f"one = load_dataset(\"PATH_OR_REPO\", \"{first}\", split=\"{first}\")",
        "```", "",
        "With langbench installed, the directory also validates and plays as it is:", "", "```bash",
        "langbench validate PATH", f"python -c \"import gymnasium, langbench.env; gymnasium.make('langbench/LanguageRearrangement-v0', data='PATH/{first}')\"",
        "```", "", "`croissant.json` describes the same files in Croissant 1.0 (with its Responsible-AI fields).", "",
        "## Splits", "",
        *_table(["split", "episodes", "files", "generator", "seed", "template digest", "catalogue digest"],
                [[split, entry.episodes, len(entry.files), entry.langbench_version, entry.seed,
                  f"`{entry.template_digest[:16]}`", f"`{entry.catalogue_digest[:16]}`"] for split, entry in splits.items()]),
        "", "Full digests and the sha256 of every file are in the `langbench` block of the header above.", "",
        "## Columns", "",
        "Every field of a langbench episode (`langbench schema` prints its JSON Schema) has a typed column.",
        "`goal` is the goal tree flattened in preorder: node 0 is the root, each node has an `op`",
        "(atom, and, or, not, exists, forall), atoms a `predicate` and `args`, quantifiers a `var` and `type`,",
        "and `children` lists node indices. `goal_pddl` is the same goal as PDDL text. `plan` is a list of",
        "`{skill, target}` steps; `subgoals[i]` lists the facts plan step i makes true.", "",
        "## Statistics", "",
        *_table(["split", *_STAT_ROWS], [[split, *(stats[split].get(row, "") for row in _STAT_ROWS)] for split in splits]),
        "", "As `langbench stats` prints them:", "", "```", *stats_lines, "```", "",
        "## Checksums", "",
        *_table(["file", "episodes", "bytes", "sha256"],
                [[f"{split}/{info.file}", info.episodes, info.bytes, f"`{info.sha256}`"]
                 for split, entry in splits.items() for info in entry.files]),
        "",
    ]
    return "\n".join(lines)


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
    try:
        return ExportMetadata.model_validate(header["langbench"])
    except ValidationError as exc:
        error = exc.errors()[0]
        raise ShardError(f"langbench.{'.'.join(map(str, error['loc']))}: {error['msg']}", path) from None
