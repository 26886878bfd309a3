"""`langbench evaluate`: the table, the JSON shape, the aggregates, one-line user errors."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner

from langbench.cli import cli
from langbench.env.evaluate import AGGREGATES, Evaluation, SplitResult
from langbench.episodes import Episode
from langbench.planning.solve import MAX_STEPS
from tests.env.helpers import renamed_copy


def test_oracle_json_on_a_dataset_root(env_root: Path, env_episodes: list[Episode]) -> None:
    result = CliRunner().invoke(cli, ["evaluate", "--agent", "oracle", "--data", str(env_root), "--json"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    assert set(report) == {"splits", "aggregate"}
    train = report["splits"]["train"]
    efficiency = sum(1 - len(e.plan) / MAX_STEPS for e in env_episodes) / len(env_episodes)
    assert train == {"success_rate": 1.0, "efficiency": pytest.approx(efficiency, abs=1e-4), "episodes": len(env_episodes)}
    assert report["aggregate"] == {name: None for name in AGGREGATES}


@pytest.mark.parametrize("agent", ["random", "explorer", "langbench.env.agents:RandomAgent"])
def test_table_on_one_split_directory(env_split: Path, agent: str) -> None:
    result = CliRunner().invoke(cli, ["evaluate", "--agent", agent, "--data", str(env_split), "--harder"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    header, row = result.output.splitlines()
    assert header.split() == ["dataset", "success", "efficiency", "episodes"]
    assert row.split()[0] == "train" and row.split()[-1] == "10"


def test_user_errors_are_one_line(tmp_path: Path, env_split: Path) -> None:
    missing = CliRunner().invoke(cli, ["evaluate", "--data", str(tmp_path / "nowhere")])
    assert missing.exit_code == 2 and len(missing.output.strip().splitlines()) == 1 and "nowhere" in missing.output
    bad = CliRunner().invoke(cli, ["evaluate", "--agent", "nope", "--data", str(env_split)])
    assert bad.exit_code == 2 and "unknown agent" in bad.output
    twice = tmp_path / "root"
    shutil.copytree(env_split, twice / "a")
    shutil.copytree(env_split, twice / "b")
    duplicate = CliRunner().invoke(cli, ["evaluate", "--data", str(twice)])
    assert duplicate.exit_code == 2 and "appears twice" in duplicate.output


def test_splits_of_a_root_are_reported_by_manifest_name(env_split: Path, tmp_path: Path) -> None:
    renamed_copy(env_split, tmp_path / "root" / "one", "rephrasing")
    renamed_copy(env_split, tmp_path / "root" / "two", "novel_objects")
    result = CliRunner().invoke(cli, ["evaluate", "--agent", "oracle", "--data", str(tmp_path / "root"), "--json"], catch_exceptions=False)
    report = json.loads(result.output)
    assert set(report["splits"]) == {"rephrasing", "novel_objects"}
    assert report["aggregate"]["paraphrastic_robustness"]["splits"] == ["rephrasing"]
    assert report["aggregate"]["behavior_generalization"]["success_rate"] == 1.0


def test_aggregates_average_the_member_splits_present() -> None:
    evaluation = Evaluation({
        "train": SplitResult(10, 10, 5.0),
        "rephrasing": SplitResult(4, 2, 1.0),
        "context": SplitResult(10, 10, 8.0),
        "novel_objects": SplitResult(5, 0, 0.0),
    })
    report = evaluation.to_json()
    assert report["aggregate"]["paraphrastic_robustness"] == {"success_rate": 0.75, "efficiency": 0.525, "splits": ["rephrasing", "context"]}
    assert report["aggregate"]["behavior_generalization"]["success_rate"] == 0.0
    table = evaluation.table().splitlines()
    assert [line.split()[0] for line in table] == ["dataset", "train", "Paraphrastic", "rephrasing", "context", "Behavior", "novel_objects"]
