"""`evaluate --log-dir` for every agent: run.json, one typed record per episode, resume, refusal of other settings."""

from __future__ import annotations

import json
import sys
from collections import Counter
from pathlib import Path

import pytest
from click.testing import CliRunner

from langbench.cli import cli
from langbench.runs.runlog import read_records, read_run
from langbench.runs.trajectory import EndReason, FailureLabel, TrajectoryRecord
from langbench.episodes import Episode


def evaluate(data: Path, agent: str, log: Path, *extra: str) -> dict:
    result = CliRunner().invoke(cli, ["evaluate", "--agent", agent, "--data", str(data), "--log-dir", str(log), "--json", *extra],
                                catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return json.loads(result.output)


def without_times(records: list[TrajectoryRecord]) -> list[dict]:
    return sorted((r.model_dump(exclude={"started", "finished"}) for r in records), key=lambda r: r["episode_id"])


@pytest.mark.parametrize("agent", ["random", "oracle", "explorer", "langbench.runs.agents:RandomAgent"])
def test_every_agent_writes_run_json_and_one_record_per_episode(env_root: Path, env_episodes: list[Episode], tmp_path: Path, agent: str) -> None:
    report = evaluate(env_root, agent, tmp_path / "log")
    written = read_run(tmp_path / "log")
    spec = written.spec
    assert spec.agent == agent and spec.harder is False and spec.data == str(env_root.resolve()) and spec.model is None
    assert set(spec.dataset) == {"train"} and len(spec.dataset["train"]) == 64 and spec.langbench_version
    assert written.options["agent"] == agent and written.options["data"] == str(env_root)  # what --config run.json reads
    records = read_records(tmp_path / "log")
    by_id = {e.episode_id: e for e in env_episodes}
    assert sorted(r.episode_id for r in records) == sorted(by_id)
    for record in records:
        episode = by_id[record.episode_id]
        assert record.instruction == episode.instruction and record.house_id == episode.house_id and record.goal_pddl == episode.goal_pddl
        assert record.reference_steps == len(episode.plan) and record.steps_taken == len(record.steps) and record.repeat == 0
        assert (record.end is EndReason.SUCCESS) == record.success and (record.label is None) == record.success
        assert record.subgoals_reached == (record.steps[-1].subgoals_reached if record.steps else 0) <= record.subgoals
        assert record.messages is None and record.requests is None
    assert report["splits"]["train"]["success_rate"] == pytest.approx(sum(r.success for r in records) / len(records), abs=1e-4)
    assert sum(report["splits"]["train"]["failures"].values()) == sum(not r.success for r in records)
    for label, count in report["splits"]["train"]["failures"].items():
        assert count == sum(r.label is not None and r.label.value == label for r in records)
        assert report["splits"]["train"]["failure_shares"][label] == round(count / len(records), 4)


@pytest.mark.parametrize("seal", [(), ("--no-seal",)], ids=["default", "unsealed"])
def test_steps_taken_counts_the_skills_that_ran(env_split: Path, tmp_path: Path, seal: tuple[str, ...]) -> None:
    """Also: an agent module found on this process's sys.path loads in its own process, sealed or not."""
    (tmp_path / "stopper.py").write_text(
        "class Stop:\n    def __init__(self, names, rng): self.stop = names.index('STOP')\n"
        "    def reset(self, observation, info): pass\n    def act(self, observation): return self.stop\n")
    sys.path.insert(0, str(tmp_path))
    try:
        evaluate(env_split, "stopper:Stop", tmp_path / "log", *seal)
    finally:
        sys.path.remove(str(tmp_path))
    records = read_records(tmp_path / "log")
    assert all(r.steps_taken == 1 and r.end is EndReason.STOP and r.steps[0].skill == "STOP" for r in records)
    sys.path.insert(0, str(tmp_path))
    try:
        table = CliRunner().invoke(cli, ["evaluate", "--agent", "stopper:Stop", "--data", str(env_split)], catch_exceptions=False).output
    finally:
        sys.path.remove(str(tmp_path))
    lines = table.splitlines()
    start = lines.index("why episodes failed, in % of the split's episodes (langbench report shows each one):")
    header, row = lines[start + 1].split(), lines[start + 2].split()
    labels = Counter(r.label.value for r in records if r.label is not None)
    assert header == ["dataset", *[label.value for label in FailureLabel if label.value in labels]] and row[0] == "train"
    assert [float(share.rstrip("%")) for share in row[1:]] == [round(100 * labels[name] / len(records), 1) for name in header[1:]]


def test_a_killed_run_resumes_to_the_same_records(env_root: Path, tmp_path: Path) -> None:
    whole = evaluate(env_root, "explorer", tmp_path / "whole")
    log = tmp_path / "killed"
    evaluate(env_root, "explorer", log)
    lines = (log / "trajectories.jsonl").read_text().splitlines(keepends=True)
    (log / "trajectories.jsonl").write_text("".join(lines[:4]) + lines[4][:40])  # four records and a torn fifth
    assert len(read_records(log)) == 4
    resumed = evaluate(env_root, "explorer", log)
    assert resumed == whole and without_times(read_records(log)) == without_times(read_records(tmp_path / "whole"))
    assert len((log / "trajectories.jsonl").read_text().splitlines()) == len(lines)


def test_other_settings_or_another_dataset_in_the_same_directory_are_refused(env_root: Path, tmp_path: Path) -> None:
    evaluate(env_root, "explorer", tmp_path / "log", "--max-episodes", "2")
    for args in (["--agent", "random"], ["--harder"]):
        result = CliRunner().invoke(cli, ["evaluate", "--agent", "explorer", "--data", str(env_root), "--log-dir", str(tmp_path / "log"), *args])
        assert result.exit_code == 2 and len(result.output.strip().splitlines()) == 1 and "use another --log-dir" in result.output
    again = evaluate(env_root, "explorer", tmp_path / "log")  # more episodes of the same run is a resume
    assert again["splits"]["train"]["episodes"] == len(read_records(tmp_path / "log"))
