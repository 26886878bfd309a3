"""`langbench evaluate`: the table, the JSON shape, the aggregates, one-line user errors."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner

from langbench.cli import cli
from langbench.runs.scores import TOTAL, EpisodeOutcome, Evaluation, SplitResult, aggregates, standard_error
from langbench.episodes import Episode
from langbench.domain import DOMAIN
from tests.env.helpers import renamed_copy


def test_oracle_json_on_a_dataset_root(env_root: Path, env_episodes: list[Episode]) -> None:
    result = CliRunner().invoke(cli, ["evaluate", "--agent", "oracle", "--data", str(env_root), "--json"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    assert set(report) == {"privileged", "sealed", "splits", "aggregate"} and report["privileged"] is True
    assert report["sealed"] is None  # langbench's own agent, in our process: nothing to seal
    train = report["splits"]["train"]
    efficiencies = [1 - len(e.plan) / DOMAIN.budget for e in env_episodes]
    assert train == {
        "success_rate": 1.0, "success_rate_se": 0.0, "clean_success_rate": 1.0, "clean_success_rate_se": 0.0, "efficiency": pytest.approx(sum(efficiencies) / len(efficiencies), abs=1e-4),
        "efficiency_se": pytest.approx(standard_error(efficiencies), abs=1e-4), "episodes": len(env_episodes),
        "format_errors": 0, "prompt_tokens": 0, "completion_tokens": 0, "gave_up": 0, "failures": {}, "failure_shares": {}, "disturbed": 0,
    }
    assert report["aggregate"] == {name: None for name in (*aggregates(), TOTAL)}


@pytest.mark.parametrize("agent", ["random", "explorer", "langbench.runs.agents:RandomAgent"])
def test_table_on_one_split_directory(env_split: Path, agent: str) -> None:
    result = CliRunner().invoke(cli, ["evaluate", "--agent", agent, "--data", str(env_split), "--harder"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    header, row, _, *legend = result.output.splitlines()
    assert header.split() == ["dataset", "success", "se", "clean", "se", "efficiency", "se", "episodes"]
    assert row.split()[0] == "train" and row.split()[-1] == "10"
    assert "1 - steps/32" in legend[1] and "k/n sets" in legend[2]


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
    def outcomes(successes: list[int], steps: int = 16, disturbed: int = 0) -> SplitResult:
        return SplitResult([EpisodeOutcome(f"e{i}", bool(s), steps if s else DOMAIN.budget, disturbed=i < disturbed) for i, s in enumerate(successes)])

    evaluation = Evaluation({
        "train": outcomes([1] * 10),
        "rephrasing": outcomes([1, 1, 0, 0], disturbed=1),  # one success swept something along: not a clean one
        "context": outcomes([1] * 10, steps=8),
        "novel_objects": outcomes([0] * 5),
    })
    report = evaluation.to_json()
    rephrasing_se = standard_error([1, 1, 0, 0])
    assert report["aggregate"]["paraphrastic_robustness"] == {
        "success_rate": 0.75, "success_rate_se": round(rephrasing_se / 2, 4),
        "clean_success_rate": 0.625, "clean_success_rate_se": round(standard_error([0, 1, 0, 0]) / 2, 4), "efficiency": 0.5,
        "efficiency_se": round(standard_error([0.5, 0.5, 0, 0]) / 2, 4), "splits": ["rephrasing", "context"]}
    assert report["aggregate"]["behavior_generalization"]["success_rate"] == 0.0
    total = report["aggregate"][TOTAL]
    assert total["splits"] == ["rephrasing", "context", "novel_objects"] and total["success_rate"] == pytest.approx(0.5, abs=1e-4)
    assert total["success_rate_se"] == pytest.approx(rephrasing_se / 3, abs=1e-4)
    assert report["splits"]["rephrasing"]["clean_success_rate"] == 0.25 and report["splits"]["rephrasing"]["success_rate"] == 0.5
    table = evaluation.table().split("\n\n")[0].splitlines()
    assert table[3].split()[:4] == ["rephrasing", "50.0%", "28.9", "25.0%"]
    assert [line.split()[0] for line in table] == ["dataset", "train", "Paraphrastic", "rephrasing", "context", "Behavior", "novel_objects", "Total",
                                                   "disturbed"]
    assert table[-2].split()[-2:] == ["3/9", "sets"]


def test_the_total_is_reported_for_every_agent(env_split: Path, tmp_path: Path) -> None:
    renamed_copy(env_split, tmp_path / "root" / "train", "train")
    renamed_copy(env_split, tmp_path / "root" / "context", "context")
    result = CliRunner().invoke(cli, ["evaluate", "--agent", "explorer", "--data", str(tmp_path / "root"), "--json"], catch_exceptions=False)
    report = json.loads(result.output)
    assert report["privileged"] is False
    assert report["aggregate"][TOTAL]["splits"] == ["context"]
    assert report["aggregate"][TOTAL]["success_rate"] == report["splits"]["context"]["success_rate"]


def test_split_and_max_episodes_pick_what_is_evaluated(env_split: Path, tmp_path: Path) -> None:
    renamed_copy(env_split, tmp_path / "root" / "a", "rephrasing")
    renamed_copy(env_split, tmp_path / "root" / "b", "context")
    args = ["evaluate", "--agent", "random", "--data", str(tmp_path / "root"), "--json", "--split", "context", "--max-episodes", "3"]
    report = json.loads(CliRunner().invoke(cli, args, catch_exceptions=False).output)
    assert list(report["splits"]) == ["context"] and report["splits"]["context"]["episodes"] == 3
    missing = CliRunner().invoke(cli, ["evaluate", "--data", str(tmp_path / "root"), "--split", "nope"])
    assert missing.exit_code == 2 and "no split 'nope'" in missing.output
