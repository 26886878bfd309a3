"""The dataset card as huggingface_hub reads it: its name, citation, sections, example record and the manifest it points to."""

from __future__ import annotations

import hashlib
import json
import re
import shutil
from pathlib import Path

import datasets
from click.testing import CliRunner
from huggingface_hub import DatasetCard

from langbench.cli import cli
from langbench.episodes import read_manifest, read_shard
from langbench.episodes.card import MANIFEST_FILE
from langbench.export.dataset_card import DEFAULT_NAME
from tests.export.conftest import EVAL_SPLIT

MY_CITATION = "@article{me2027, title = {My regenerated rearrangement data}, author = {Me, A.}, year = {2027}}\n"


def test_huggingface_hub_reads_the_card_and_its_fields(exported: Path, source_root: Path) -> None:
    card = DatasetCard.load(exported / "README.md")
    data = card.data.to_dict()
    assert data["pretty_name"] == DEFAULT_NAME != exported.name
    assert (data["license"], data["language"], data["task_categories"]) == ("mit", ["en"], ["robotics"])
    assert data["annotations_creators"] == ["machine-generated"] and data["size_categories"] == ["n<1K"]
    assert [config["config_name"] for config in data["configs"]] == ["default", "train", EVAL_SPLIT]
    assert data["langbench"]["manifest"] == MANIFEST_FILE
    text = card.text
    for section in ("## Loading", "## Splits", "## An example record", "## Dataset creation", "## Limitations", "## Citation"):
        assert section in text, section
    assert "**This is a regeneration, not the official release**" in text
    assert "PATH_OR_REPO" not in text and "physics-settled" not in text and "settled by physics" not in text
    assert "Large Language Models as Generalizable Policies for Embodied Tasks" in text and "@misc{langbench" in text
    assert len(str(card).splitlines()) < 200, "a concise card: the checksums live in the manifest file"
    example = json.loads(re.search(r"```json\n(.*?)\n```", text, re.S).group(1))
    first = next(read_shard(source_root / "train" / read_manifest(source_root / "train").shards[0].file))
    assert (example["episode_id"], example["instruction"], example["plan"]) == (first.episode_id, first.instruction, first.plan)
    assert example["objects"][-1] == f"... {len(first.objects) - 2} more"


def test_the_manifest_file_holds_every_checksum_the_card_points_to(exported: Path) -> None:
    card = DatasetCard.load(exported / "README.md")
    manifest_bytes = (exported / MANIFEST_FILE).read_bytes()
    assert card.data.to_dict()["langbench"]["manifest_sha256"] == hashlib.sha256(manifest_bytes).hexdigest()
    files = {f"{split}/{info['file']}": info["sha256"] for split, entry in json.loads(manifest_bytes)["splits"].items()
             for info in entry["files"]}
    assert files == {p.relative_to(exported).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest() for p in exported.glob("*/*.parquet")}
    assert not any(sha in str(card) for sha in files.values())


def test_croissant_cites_the_paper(exported: Path) -> None:
    document = json.loads((exported / "croissant.json").read_text())
    assert document["name"] == DEFAULT_NAME
    assert document["citeAs"].startswith("@inproceedings{szot2024llarp") and "Szot, Andrew" in document["citeAs"]
    assert "not its official release" in document["rai:dataCollection"]


def test_name_and_citation_options_reach_card_and_croissant(source_root: Path, tmp_path: Path, hf_cache: Path) -> None:
    bib = tmp_path / "me.bib"
    bib.write_text(MY_CITATION)
    out = tmp_path / "mine"
    result = CliRunner().invoke(cli, ["export", str(source_root), "--out", str(out), "--name", "My LR data", "--citation", str(bib)],
                                catch_exceptions=False)
    assert result.exit_code == 0, result.output
    card = DatasetCard.load(out / "README.md")
    assert card.data.pretty_name == "My LR data" and MY_CITATION.strip() in card.text and "szot2024llarp" not in card.text
    assert "| `train` | 6 | 6 |" in card.text  # the CLI adds langbench stats' columns: unique instructions, ...
    assert json.loads((out / "croissant.json").read_text())["citeAs"] == MY_CITATION
    assert len(datasets.load_dataset(str(out), cache_dir=str(hf_cache))["train"]) == 6


def test_a_citation_that_is_not_bibtex_is_a_user_error(source_root: Path, tmp_path: Path) -> None:
    bib = tmp_path / "me.txt"
    bib.write_text("Me, 2027. My data.")
    result = CliRunner().invoke(cli, ["export", str(source_root), "--out", str(tmp_path / "o"), "--citation", str(bib)])
    assert result.exit_code == 2 and "--citation: not BibTeX" in result.output and not (tmp_path / "o").exists()


def test_an_edited_manifest_file_is_refused_in_one_line(exported: Path, tmp_path: Path) -> None:
    copy = shutil.copytree(exported, tmp_path / "copy")
    manifest = copy / MANIFEST_FILE
    manifest.write_text(manifest.read_text().replace('"seed": 5', '"seed": 6', 1))
    result = CliRunner().invoke(cli, ["validate", str(copy)])
    assert result.exit_code == 2 and f"{manifest}: sha256 differs from the card's manifest_sha256" in result.output
    assert len(result.output.strip().splitlines()) == 1


def test_a_card_of_the_old_format_is_refused_with_what_to_do(exported: Path, tmp_path: Path) -> None:
    copy = shutil.copytree(exported, tmp_path / "copy")
    card = copy / "README.md"
    card.write_text(card.read_text().replace("export_format: 2", "export_format: 1", 1))
    result = CliRunner().invoke(cli, ["stats", str(copy)])
    assert result.exit_code == 2 and "langbench.export_format: 1, this version reads 2: export the source dataset again" in result.output
