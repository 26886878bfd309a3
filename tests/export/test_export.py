"""langbench export end to end: what datasets, mlcroissant, validate and the env make of the exported directory."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import datasets
import gymnasium
import mlcroissant
import pytest
import yaml
from click.testing import CliRunner

import langbench.env  # noqa: F401  (registers the env ids)
from langbench import __version__
from langbench.cli import cli
from langbench.episodes import Episode, read_manifest, read_shard
from langbench.errors import ShardError
from langbench.export import publish
from langbench.episodes.arrow import row_episode
from langbench.episodes.card import read_card
from tests.export.conftest import EVAL_SPLIT

PLAIN_FIELDS = ("episode_id", "schema_version", "split", "family", "phrasing_index", "instruction", "goal_pddl",
                "house_id", "subgoals", "seed")


def shard_episodes(split_dir: Path) -> list[Episode]:
    return [e for shard in read_manifest(split_dir).shards for e in read_shard(split_dir / shard.file)]


def test_cli_export_writes_parquet_card_and_croissant(source_root: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    result = CliRunner().invoke(cli, ["export", str(source_root), "--format", "parquet", "--out", str(out)], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    assert result.output.strip().endswith(f"10 episodes of 2 splits in 3 Parquet files ({sum(p.stat().st_size for p in out.glob('*/*.parquet')):,} bytes) -> {out}, with README.md, export_manifest.json and croissant.json")
    assert sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()) == [
        ".langbench-output.json", "README.md", "croissant.json", "export_manifest.json", f"{EVAL_SPLIT}/{EVAL_SPLIT}-00000.parquet",
        "train/train-00000.parquet", "train/train-00001.parquet"]
    assert not list(tmp_path.glob(".out*")), "staging directory left behind"


def test_card_header_declares_configs_license_and_its_manifest_provenance(exported: Path, source_root: Path) -> None:
    text = (exported / "README.md").read_text()
    header = yaml.safe_load(text.split("---\n")[1])
    assert header["license"] == "mit"
    configs = {config["config_name"]: config for config in header["configs"]}
    assert set(configs) == {"default", "train", EVAL_SPLIT} and configs["default"]["default"] is True
    assert configs[EVAL_SPLIT]["data_files"] == [{"split": EVAL_SPLIT, "path": f"{EVAL_SPLIT}/*.parquet"}]
    metadata = read_card(exported)
    assert metadata is not None and metadata.exported_by == __version__
    for split in ("train", EVAL_SPLIT):
        manifest, entry = read_manifest(source_root / split), metadata.splits[split]
        assert (entry.seed, entry.langbench_version, entry.template_digest, entry.catalogue_digest) == (
            manifest.seed, manifest.langbench_version, manifest.template_digest, manifest.catalogue_digest)
        assert entry.episodes == manifest.episodes and entry.source_sha256 == [s.sha256 for s in manifest.shards]
        assert sum(info.episodes for info in entry.files) == manifest.episodes
    assert "| `train` | 6 |" in text


def test_datasets_loads_every_split_equal_to_the_shards(exported: Path, source_root: Path, hf_cache: Path) -> None:
    loaded = datasets.load_dataset(str(exported), cache_dir=str(hf_cache))
    assert {name: len(split) for name, split in loaded.items()} == {"train": 6, EVAL_SPLIT: 4}
    for name, split in loaded.items():
        originals = shard_episodes(source_root / name)
        for row, original in zip(split, originals, strict=True):
            for field in PLAIN_FIELDS:
                assert row[field] == getattr(original, field), f"{original.episode_id}.{field}"
            assert row_episode(row) == original
            assert [o["position"] for o in row["objects"]] == [list(o.position) for o in original.objects]
    one = datasets.load_dataset(str(exported), EVAL_SPLIT, cache_dir=str(hf_cache))
    assert list(one) == [EVAL_SPLIT] and len(one[EVAL_SPLIT]) == 4


def test_the_jsonl_shards_themselves_load_with_the_json_builder(source_root: Path, hf_cache: Path) -> None:
    files = {"train": sorted(str(p) for p in (source_root / "train").glob("*.jsonl.gz"))}
    loaded = datasets.load_dataset("json", data_files=files, cache_dir=str(hf_cache))
    originals = shard_episodes(source_root / "train")
    assert loaded["train"]["episode_id"] == [e.episode_id for e in originals]
    assert loaded["train"][0]["plan"] == originals[0].plan


def test_mlcroissant_loads_every_record(exported: Path, source_root: Path) -> None:
    dataset = mlcroissant.Dataset(jsonld=exported / "croissant.json")
    for split, count in (("train", 6), (EVAL_SPLIT, 4)):
        def plain(value: object) -> object:
            if isinstance(value, bytes):
                return value.decode()
            if isinstance(value, list):
                return [plain(v) for v in value]
            if isinstance(value, dict):
                return {key.rsplit("/", 1)[-1]: plain(v) for key, v in value.items()}
            return value

        records = [plain(record) for record in dataset.records(record_set=split)]
        assert len(records) == count
        by_id = {record["episode_id"]: row_episode(record) for record in records}
        assert by_id == {e.episode_id: e for e in shard_episodes(source_root / split)}
    document = json.loads((exported / "croissant.json").read_text())
    assert document["conformsTo"] == "http://mlcommons.org/croissant/1.0"
    assert document["rai:personalSensitiveInformation"] and document["rai:dataCollectionType"]


def test_validate_accepts_the_export_and_catches_a_changed_byte(exported: Path, tmp_path: Path) -> None:
    result = CliRunner().invoke(cli, ["validate", str(exported)], catch_exceptions=False)
    assert result.exit_code == 0 and result.output.strip().endswith("OK: 10 episodes checked"), result.output
    copy = shutil.copytree(exported, tmp_path / "copy")
    victim = copy / "train" / "train-00001.parquet"
    data = bytearray(victim.read_bytes())
    data[len(data) // 2] ^= 0xFF
    victim.write_bytes(bytes(data))
    result = CliRunner().invoke(cli, ["validate", str(copy / "train")], catch_exceptions=False)
    assert result.exit_code == 1 and "train/train-00001.parquet: sha256 differs from the manifest" in result.output


def test_gymnasium_plays_an_exported_split(exported: Path, source_root: Path) -> None:
    env = gymnasium.make("langbench/LanguageRearrangement-v0", data=exported / "train")
    originals = shard_episodes(source_root / "train")
    for index, episode in enumerate(originals):
        observation, info = env.reset(options={"episode_index": index})
        assert observation["instruction"].rstrip("\0").startswith(episode.instruction[:20])
        for skill in episode.plan:
            _, _, terminated, _, step = env.step(env.unwrapped.action_names.index(skill))
        assert terminated and step["success"], episode.episode_id
    env.close()


def test_export_is_deterministic_and_replaces_a_previous_export(source_root: Path, exported: Path, tmp_path: Path) -> None:
    again = tmp_path / "published"
    publish.export_dataset(source_root, again, license_id="cc-by-4.0")
    publish.export_dataset(source_root, again)  # over the first: replaced whole
    files = sorted(p.relative_to(exported) for p in exported.rglob("*") if p.is_file())
    assert files == sorted(p.relative_to(again) for p in again.rglob("*") if p.is_file())
    for name in files:
        assert (exported / name).read_bytes() == (again / name).read_bytes(), name


def test_someone_elses_directory_is_never_overwritten(source_root: Path, tmp_path: Path) -> None:
    out = tmp_path / "notes"
    out.mkdir()
    (out / "mine.txt").write_text("keep me")
    result = CliRunner().invoke(cli, ["export", str(source_root), "--out", str(out)], catch_exceptions=False)
    assert result.exit_code == 2 and "not an earlier output" in result.output
    assert [p.name for p in out.iterdir()] == ["mine.txt"]


def test_metadata_mlcroissant_rejects_is_refused_and_the_previous_export_stays(
        source_root: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "out"
    publish.export_dataset(source_root, out)
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    real = publish.croissant_metadata

    def broken(*args: object, **kwargs: object) -> dict[str, object]:
        document = real(*args, **kwargs)  # type: ignore[arg-type]
        document["recordSet"][0]["field"][0]["source"]["fileSet"]["@id"] = "no-such-file-set"
        return document

    monkeypatch.setattr(publish, "croissant_metadata", broken)
    with pytest.raises(ShardError, match="mlcroissant rejects"):
        publish.export_dataset(source_root, out, license_id="cc-by-4.0")
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before
    assert not list(tmp_path.glob(".out*"))


def test_a_corrupt_source_shard_is_one_line_and_writes_nothing(source_root: Path, tmp_path: Path) -> None:
    source = shutil.copytree(source_root, tmp_path / "source")
    (source / "train" / "train-00001.jsonl.gz").write_bytes(b"not gzip")
    result = CliRunner().invoke(cli, ["export", str(source), "--out", str(tmp_path / "out")], catch_exceptions=False)
    assert result.exit_code == 2 and "train-00001.jsonl.gz: missing, or sha256 differs" in result.output
    assert len(result.output.strip().splitlines()) == 1 and not (tmp_path / "out").exists()


def test_a_publication_date_reaches_croissant_and_a_bad_one_is_a_user_error(source_root: Path, tmp_path: Path) -> None:
    out = tmp_path / "dated"
    result = CliRunner().invoke(cli, ["export", str(source_root), "--out", str(out), "--date", "2026-12-15"], catch_exceptions=False)
    assert result.exit_code == 0 and json.loads((out / "croissant.json").read_text())["datePublished"] == "2026-12-15"
    result = CliRunner().invoke(cli, ["export", str(source_root), "--out", str(tmp_path / "o"), "--date", "15/12/2026"])
    assert result.exit_code == 2 and "--date: '15/12/2026' is not a YYYY-MM-DD date" in result.output


def test_an_unknown_license_is_a_user_error(source_root: Path, tmp_path: Path) -> None:
    result = CliRunner().invoke(cli, ["export", str(source_root), "--out", str(tmp_path / "o"), "--license", "wtfpl"])
    assert result.exit_code == 2 and "unknown license 'wtfpl'" in result.output


def test_format_chooses_the_file_format_and_an_unwritten_one_is_a_user_error(source_root: Path, tmp_path: Path) -> None:
    out = tmp_path / "o"
    result = CliRunner().invoke(cli, ["export", str(source_root), "--out", str(out), "--format", "csv"])
    assert result.exit_code == 2 and result.output.strip().splitlines() == [
        "Error: --format: 'csv' is not a format export writes; it writes parquet"]
    assert not out.exists()
    with pytest.raises(ShardError, match="'jsonl' is not a format export writes"):
        publish.export_dataset(source_root, out, file_format="jsonl")
