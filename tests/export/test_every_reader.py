"""Every command that reads a dataset reads an export (Parquet + card) as it reads the JSONL shards it was made from."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from click.testing import CliRunner

from langbench.cli import cli
from tests.export.conftest import EVAL_SPLIT


def run(*args: str) -> tuple[int, str]:
    result = CliRunner().invoke(cli, list(args), catch_exceptions=False)
    return result.exit_code, result.output


def test_stats_of_an_export_equal_those_of_its_source(exported: Path, source_root: Path) -> None:
    code, of_export = run("stats", str(exported), "--json")
    assert code == 0, of_export
    assert json.loads(of_export) == json.loads(run("stats", str(source_root), "--json")[1])
    code, one = run("stats", str(exported / EVAL_SPLIT), "--json")
    assert code == 0 and list(json.loads(one)["splits"]) == [EVAL_SPLIT]


def test_stats_refuses_a_damaged_parquet_file_by_name(exported: Path, tmp_path: Path) -> None:
    copy = shutil.copytree(exported, tmp_path / "copy")
    victim = copy / "train" / "train-00001.parquet"
    victim.write_bytes(victim.read_bytes()[:-10] + b"0123456789")
    code, output = run("stats", str(copy))
    assert code == 2 and f"{victim}: sha256 differs" in output and len(output.strip().splitlines()) == 1


def test_render_draws_an_episode_of_an_exported_parquet_file(exported: Path, source_root: Path, tmp_path: Path) -> None:
    picture, again = tmp_path / "export.png", tmp_path / "source.png"
    code, output = run("render", str(exported / "train" / "train-00001.parquet"), "--index", "1", "--out", str(picture))
    assert code == 0 and output.strip() == f"train-00001-00001 -> {picture}"
    run("render", str(source_root / "train" / "train-00001.jsonl.gz"), "--index", "1", "--out", str(again))
    assert picture.read_bytes() == again.read_bytes()


def test_render_refuses_a_parquet_file_the_card_does_not_list(exported: Path, tmp_path: Path) -> None:
    copy = shutil.copytree(exported, tmp_path / "copy")
    stray = copy / "train" / "stray.parquet"
    shutil.copy(copy / "train" / "train-00000.parquet", stray)
    code, output = run("render", str(stray), "--out", str(tmp_path / "x.png"))
    assert code == 2 and "not listed in the export card" in output


def test_export_pddl_of_an_export_writes_the_same_problems_as_of_its_source(exported: Path, source_root: Path, tmp_path: Path) -> None:
    code, output = run("export-pddl", str(exported), "--out", str(tmp_path / "from_export"))
    assert code == 0 and output.startswith("10 problems"), output
    run("export-pddl", str(source_root), "--out", str(tmp_path / "from_source"))
    files = sorted(p.relative_to(tmp_path / "from_source") for p in (tmp_path / "from_source").rglob("*.pddl"))
    assert files == sorted(p.relative_to(tmp_path / "from_export") for p in (tmp_path / "from_export").rglob("*.pddl"))
    assert all((tmp_path / "from_export" / f).read_text() == (tmp_path / "from_source" / f).read_text() for f in files)
    code, output = run("export-pddl", str(exported / EVAL_SPLIT), "--out", str(tmp_path / "one"))
    assert code == 0 and (tmp_path / "one" / "domain.pddl").is_file() and len(list((tmp_path / "one").glob(f"{EVAL_SPLIT}-*.pddl"))) == 4
