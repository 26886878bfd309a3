"""Build the README.md dataset card with huggingface_hub's DatasetCard: hub metadata, then a short page for people.

The YAML header comes from `DatasetCardData` (configs for `load_dataset`, license, size, creators) plus a
small `langbench` block that points at the export's manifest file, which holds each split's generation
record and every file's sha256 (`card.read_card` follows it). The page says what the data is (a
regeneration, not the official release), how to load it, one example record, how it was made, its
limitations and how to cite it; `croissant.json` cites the same paper.
"""

from __future__ import annotations

import json
from typing import Any

from huggingface_hub import DatasetCard, DatasetCardData

from langbench import __version__
from langbench.episodes import Episode
from langbench.errors import DISTRIBUTION
from langbench.episodes.card import EXPORT_FORMAT, MANIFEST_FILE, CardRecord, ExportMetadata

DEFAULT_NAME = "Language Rearrangement (langbench regeneration)"
PAPER_BIBTEX = """@inproceedings{szot2024llarp,
  title     = {Large Language Models as Generalizable Policies for Embodied Tasks},
  author    = {Szot, Andrew and Schwarzer, Max and Agrawal, Harsh and Mazoure, Bogdan and Talbott, Walter and
               Metcalf, Katherine and Mackraz, Natalie and Hjelm, Devon and Toshev, Alexander},
  booktitle = {The Twelfth International Conference on Learning Representations (ICLR)},
  year      = {2024},
  url       = {https://llm-rl.github.io}
}"""
TOOL_BIBTEX = f"""@misc{{langbench,
  title        = {{langbench: a pip-installable regeneration of the Language Rearrangement benchmark}},
  howpublished = {{Python package {DISTRIBUTION}}},
  note         = {{Version {__version__}}}
}}"""
DEFAULT_CITATION = f"{PAPER_BIBTEX}\n\n{TOOL_BIBTEX}"
DESCRIPTION = (
    "A regeneration of the Language Rearrangement benchmark (Szot et al., ICLR 2024) by langbench, not the official "
    "release: English instructions, houses of receptacles with objects placed at rest, each goal as a logic tree and as "
    "PDDL, and an optimal plan of high-level skills found by a STRIPS planner. Held-out splits test generalisation."
)
_SIZE_CATEGORIES = ((1_000, "n<1K"), (10_000, "1K<n<10K"), (100_000, "10K<n<100K"), (1_000_000, "100K<n<1M"),
                    (10_000_000, "1M<n<10M"))  # the hub's size_categories labels
_STAT_COLUMNS = (("unique_instructions", "unique instructions"), ("words_mean", "words"), ("plan_mean", "plan length"),
                 ("objects_mean", "objects"))
_EXAMPLE_FIELDS = ("episode_id", "split", "family", "instruction", "goal_pddl", "house_id", "plan", "subgoals")


def card_data(name: str, license_id: str, metadata: ExportMetadata, manifest_sha256: str) -> DatasetCardData:
    """The header: a `default` config with every split, one config per split, and the pointer to the manifest file."""
    total = sum(split.episodes for split in metadata.splits.values())
    size = next((label for bound, label in _SIZE_CATEGORIES if total < bound), "10M<n<100M")
    data_files = [{"split": split, "path": f"{split}/*.parquet"} for split in metadata.splits]
    configs: list[dict[str, Any]] = [{"config_name": "default", "default": True, "data_files": data_files}]
    configs += [{"config_name": entry["split"], "data_files": [dict(entry)]} for entry in data_files]
    record = CardRecord(export_format=EXPORT_FORMAT, exported_by=metadata.exported_by, manifest=MANIFEST_FILE,
                        manifest_sha256=manifest_sha256)
    return DatasetCardData(
        pretty_name=name, license=license_id, language=["en"], multilinguality=["monolingual"],
        language_creators=["expert-generated"], annotations_creators=["machine-generated"], source_datasets=["original"],
        task_categories=["robotics"], size_categories=[size],
        tags=["embodied-ai", "rearrangement", "instruction-following", "planning", "pddl", "synthetic"],
        configs=configs, langbench=record.model_dump(mode="json"),
    )


def _table(header: list[str], rows: list[list[Any]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return lines + ["| " + " | ".join(str(cell) for cell in row) + " |" for row in rows]


def example_record(episode: Episode) -> str:
    """One episode as JSON, one field a line, its objects cut to the first two (a house holds about thirty)."""
    record: dict[str, Any] = {field: getattr(episode, field) for field in _EXAMPLE_FIELDS}
    record["goal"] = episode.goal
    objects = [obj.model_dump(mode="json") for obj in episode.objects]
    record["objects"] = objects[:2] + ([f"... {len(objects) - 2} more"] if len(objects) > 2 else [])
    lines = [f"  {json.dumps(key)}: {json.dumps(value, ensure_ascii=False)}" for key, value in record.items()]
    return "{\n" + ",\n".join(lines) + "\n}"


def build_card(name: str, license_id: str, metadata: ExportMetadata, manifest_sha256: str, example: Episode,
               statistics: dict[str, dict[str, Any]] | None, citation: str, load_path: str) -> DatasetCard:
    """The whole card. `statistics` is `langbench stats --json`'s per-split block (None leaves its columns out)."""
    splits = metadata.splits
    first = next(iter(splits))
    columns = [label for _, label in _STAT_COLUMNS] if statistics else []
    rows = [[f"`{split}`", entry.episodes, *([statistics[split].get(key, "") for key, _ in _STAT_COLUMNS] if statistics else []),
             entry.seed, entry.langbench_version] for split, entry in splits.items()]
    total = sum(entry.episodes for entry in splits.values())
    body = [
        f"# {name}", "",
        f"{total:,} episodes of the **Language Rearrangement** benchmark (Szot et al., \"Large Language Models as "
        f"Generalizable Policies for Embodied Tasks\", ICLR 2024) in {len(splits)} splits, generated by langbench "
        f"{metadata.exported_by}. **This is a regeneration, not the official release**: it follows the paper's "
        "description with its own templates, houses and objects, so its episodes, sentences and scores differ from "
        "the release's (Habitat episode pickles published with the paper's code).", "",
        "Each episode holds an English instruction, a house of receptacles with the objects in it, the goal the "
        "instruction asks for (a logic tree and PDDL), and an optimal plan of high-level skills with its subgoals.", "",
        "## Loading", "", "```python", "from datasets import load_dataset", "",
        f"splits = load_dataset(\"{load_path}\")  # this directory (or its hub repository): every split",
        f"one = load_dataset(\"{load_path}\", \"{first}\", split=\"{first}\")", "```", "",
        f"With langbench installed (`pip install '{DISTRIBUTION}'`), `langbench validate`, `langbench stats` and the "
        "Gymnasium environment `langbench/LanguageRearrangement-v0` (`data=` a split directory) read this directory as it is.", "",
        "## Splits", "",
        *_table(["split", "episodes", *columns, "seed", "generator"], rows), "",
        "`train` is for training; the others are evaluation splits in houses never seen in training (`new_scenes` "
        "keeps the train instructions). Columns other than episodes are means per episode.", "",
        "## An example record", "",
        "Every field of a langbench episode is a typed column (`langbench schema` prints the JSON Schema). In the "
        "Parquet files `goal` is the tree flattened in preorder (node 0 the root, `children` as node indices) and "
        "`plan` a list of `{skill, target}`; here is the episode as langbench reads it:", "",
        "```json", example_record(example), "```", "",
        "## Dataset creation", "",
        "Nothing is collected from people or the web. langbench binds the placeholders of hand-written instruction "
        "templates to object categories and receptacles of a fixed catalogue, builds one of 105 procedural houses "
        "(63 train, 21 validation, 21 test), and places the objects exactly at rest poses of their shapes, apart from "
        "each other, so a scene is accepted without simulating it; pybullet settles a scene only where objects would "
        "touch and contact needs it. A STRIPS planner (pyperplan A*) then "
        "proves every goal reachable within 32 skills and stores the optimal plan; rejected candidates are counted "
        "per reason. The same seed and generator version give byte-identical data.", "",
        f"`{MANIFEST_FILE}` records, per split, the generator version, seed, template and catalogue digests, the "
        "task mix and rejection counts, and per file its episode count, size and sha256. `croissant.json` describes "
        "the files in Croissant 1.0 with its Responsible-AI fields.", "",
        "## Limitations", "",
        "- Not the official release: the official houses, object meshes and instructions are not in it, and results "
        "on it are not the paper's numbers.",
        "- Skills are symbolic and executed kinematically; success measures instruction following and planning, not "
        "low-level control, and the houses are simple procedural layouts rather than scanned homes.",
        "- The language is that of a small English template library, narrower than crowd-written instructions.", "",
        "## Citation", "", "```bibtex", citation.strip(), "```", "",
    ]
    return DatasetCard(f"---\n{card_data(name, license_id, metadata, manifest_sha256).to_yaml()}\n---\n\n" + "\n".join(body))
