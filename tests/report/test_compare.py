"""`langbench compare`: McNemar's exact p-value (scipy's binomial test) against a hand computation, the paired bootstrap against scipy's."""

from __future__ import annotations

import json
import math
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from langbench.cli import cli
from langbench.runs.trajectory import EndReason, TrajectoryRecord
from langbench.episodes.names import episode_id
from langbench.report.compare import compare_runs, mcnemar_exact, paired_bootstrap
from langbench.report.runs import Run
from langbench.runs.spec import RunSpec

A = [1, 1, 1, 1, 0, 0, 1, 0]  # a small table: episode i solved by run A, by run B
B = [0, 0, 0, 1, 0, 1, 1, 0]


def record(split: str, number: int, success: bool, disturbed: bool = False) -> TrajectoryRecord:
    moment = datetime(2026, 1, 1, tzinfo=timezone.utc)
    return TrajectoryRecord(split=split, episode_id=episode_id(split, 0, number), instruction="x", house_id="house_000", goal_pddl="(x)",
                            reference_steps=2, subgoals=2, steps=[], steps_taken=0, success=success,
                            end=EndReason.SUCCESS if success else EndReason.STOP, subgoals_reached=0, goal_facts=[],
                            started=moment, finished=moment, disturbed=["apple_1"] if disturbed else [])


def spec(agent: str) -> RunSpec:
    return RunSpec(agent=agent, data="", dataset={}, langbench_version="test")


def run(name: str, table: dict[str, list[int]]) -> Run:
    return Run(Path(name), spec(name), [record(split, i, bool(s)) for split, column in table.items() for i, s in enumerate(column)])


def test_mcnemar_by_hand() -> None:
    # 3 episodes only A solved, 1 only B: p = 2 * P[Bin(4, 1/2) <= 1] = 2 * (1 + 4) / 16, whichever run is A
    assert mcnemar_exact(3, 1) == pytest.approx(10 / 16) and mcnemar_exact(1, 3) == pytest.approx(10 / 16)
    # 6 and 1: 2 * (1 + 7) / 128
    assert mcnemar_exact(6, 1) == pytest.approx(16 / 128)
    assert mcnemar_exact(0, 0) == 1.0  # no discordant episode: nothing tells the runs apart (scipy refuses n = 0)
    assert mcnemar_exact(2, 2) == 1.0 and mcnemar_exact(0, 1) == 1.0  # capped at 1
    assert mcnemar_exact(10, 0) == pytest.approx(2 / 2**10)


def test_bootstrap_by_hand() -> None:
    rng = np.random.default_rng(0)
    same = np.ones(5, dtype=bool)
    assert paired_bootstrap([(same, ~same)], rng) == (1.0, 1.0)  # every resample differs by exactly 1
    # two episodes, differences 1 and 0: a resample's mean is 0, 1/2 or 1 with chance 1/4, 1/2, 1/4,
    # so the 2.5% and 97.5% quantiles are 0 and 1
    assert paired_bootstrap([(np.array([1, 1]), np.array([0, 1]))], rng) == (0.0, 1.0)


def test_bootstrap_against_scipy() -> None:
    from scipy import stats

    ours = paired_bootstrap([(np.array(A), np.array(B))], np.random.default_rng(1), resamples=20_000)
    theirs = stats.bootstrap((np.array(A, float), np.array(B, float)), lambda a, b, axis=-1: a.mean(axis) - b.mean(axis),
                             paired=True, vectorized=True, n_resamples=20_000, method="percentile", random_state=2).confidence_interval
    assert ours == pytest.approx((theirs.low, theirs.high), abs=0.126)  # a resample's mean moves in steps of 1/8


def test_compare_rows_and_total() -> None:
    comparison = compare_runs(run("a", {"rephrasing": A, "context": A[:4]}), run("b", {"rephrasing": B, "context": B[:4]}))
    rows = {row.name: row for row in comparison.rows}
    assert list(rows) == ["rephrasing", "context", "total"]
    rephrasing = rows["rephrasing"]
    assert (rephrasing.success_a, rephrasing.success_b, rephrasing.p_value) == (5 / 8, 3 / 8, pytest.approx(10 / 16))
    assert rephrasing.only_a == [episode_id("rephrasing", 0, slot) for slot in range(3)] and rephrasing.only_b == [episode_id("rephrasing", 0, 5)]
    total = rows["total"]  # the mean of the split rates, McNemar over the pooled discordant episodes (6 only A, 1 only B)
    assert total.success_a == pytest.approx((5 / 8 + 1) / 2) and total.success_b == pytest.approx((3 / 8 + 1 / 4) / 2)
    assert total.p_value == pytest.approx(2 * (1 + 7) / 2**7) and len(total.only_a) == 6
    low, high = total.interval
    assert low <= total.difference <= high


def test_clean_success_is_compared_beside_success() -> None:
    """A solves the same episodes as B, but swept an object along in three of them: equal success, A behind on clean success."""
    a = Run(Path("a"), spec("a"), [record("context", i, bool(s), disturbed=i < 3) for i, s in enumerate(A)])
    b = run("b", {"context": A})
    comparison = compare_runs(a, b)
    success, clean = ({row.name: row for row in rows} for rows in (comparison.rows, comparison.clean_rows))
    assert success["context"].difference == 0 and success["context"].p_value == 1.0
    assert clean["context"].success_a == 2 / 8 and clean["context"].success_b == 5 / 8
    assert clean["context"].only_b == [episode_id("context", 0, i) for i in range(3)] and clean["context"].p_value == pytest.approx(2 / 8)
    assert comparison.to_json()["clean_splits"]["total"]["difference"] == pytest.approx(-3 / 8)
    assert "clean success" in comparison.table()


def test_the_cli_compares_and_refuses_other_episodes(runs: dict[str, Path], small_train: Path, tmp_path: Path) -> None:
    result = CliRunner().invoke(cli, ["compare", str(runs["oracle"]), str(runs["explorer"]), "--json"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    train = json.loads(result.output)["splits"]["train"]
    explorer = [json.loads(line)["success"] for line in (runs["explorer"] / "trajectories.jsonl").read_text().splitlines()]
    assert train["success_a"] == 1.0 and train["success_b"] == pytest.approx(sum(explorer) / len(explorer), abs=1e-4)
    assert len(train["only_a"]) == explorer.count(False) and train["only_b"] == []
    fewer = CliRunner().invoke(cli, ["evaluate", "--agent", "oracle", "--data", str(small_train), "--log-dir", str(tmp_path / "few"),
                                     "--max-episodes", "3"], catch_exceptions=False)
    assert fewer.exit_code == 0
    refused = CliRunner().invoke(cli, ["compare", str(runs["oracle"]), str(tmp_path / "few")])
    assert refused.exit_code == 2 and len(refused.output.strip().splitlines()) == 1 and "different episodes" in refused.output
    assert math.isfinite(train["mcnemar_p"])
    clean = json.loads(result.output)["clean_splits"]["train"]
    assert clean["success_a"] == 1.0 and clean["success_b"] <= train["success_b"]
