"""The one harness: a new kind of player is a class and a registration line; the budget is the skill table's; run.json is the spec."""

from __future__ import annotations

import asyncio
import dataclasses
import json
from pathlib import Path
from typing import Any

import pytest
from click.testing import CliRunner

from langbench.cli import cli
from langbench.domain import DOMAIN, STOP
from langbench.env.env import LanguageRearrangementEnv
from langbench.episodes import Episode
from langbench.runs import players
from langbench.runs.agents import OracleAgent
from langbench.runs.loop import play_split
from langbench.runs.player import AgentPlayer, Played, Player
from langbench.runs.recording import EpisodeRecorder
from langbench.runs.runlog import RunLog, read_records, read_run
from langbench.runs.spec import RunFile, RunSpec
from langbench.runs.trajectory import EndReason, FailureLabel


class PlanReader(Player):
    """A test-local kind of player: it plays each episode's stored plan, several episodes in flight, and says it is privileged."""

    name = "plan-reader"
    privileged = True
    concurrency = 3

    def __init__(self) -> None:
        self.played: list[tuple[int, int]] = []

    async def play(self, env: LanguageRearrangementEnv, index: int, repeat: int) -> Played:
        env.reset(options={"episode_index": index})
        recorder = EpisodeRecorder(env, repeat)
        for skill in (*env.episode.plan, STOP):
            await asyncio.sleep(0)  # let the other plays in flight step in between
            _, reward, terminated, truncated, info = env.step(env.action_names.index(skill))
            recorder.step(skill, reward, terminated, truncated, info)
            if terminated or truncated:
                break
        self.played.append((index, repeat))
        return Played(recorder.finish())


def test_a_new_kind_of_player_is_one_class_and_one_registration_line(env_root: Path, env_episodes: list[Episode], tmp_path: Path,
                                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    made: list[PlanReader] = []
    monkeypatch.setitem(players.PLAYERS, "plan-reader", lambda agent, options: made.append(PlanReader()) or made[-1])
    log = tmp_path / "log"
    command = ["evaluate", "--agent", "plan-reader", "--data", str(env_root), "--repeats", "2", "--log-dir", str(log), "--json"]
    result = CliRunner().invoke(cli, command, catch_exceptions=False)
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    assert report["privileged"] is True and report["splits"]["train"]["episodes"] == 2 * len(env_episodes)
    assert report["splits"]["train"]["success_rate"] == 1.0 and report["splits"]["train"]["repeats"] == 2
    assert sorted(made[0].played) == [(i, r) for i in range(len(env_episodes)) for r in range(2)]
    records = read_records(log)
    assert sorted((r.episode_id, r.repeat) for r in records) == sorted((e.episode_id, r) for e in env_episodes for r in range(2))
    assert read_run(log).spec.agent == "plan-reader" and read_run(log).spec.repeats == 2 and read_run(log).spec.privileged
    again = CliRunner().invoke(cli, command, catch_exceptions=False)  # resumed: every play is read back, none played
    assert json.loads(again.output) == report and made[1].played == []


def test_an_option_of_another_kind_of_player_is_one_line(env_root: Path) -> None:
    for option, value, owner in (("--model", "m", "--agent llm"), ("--checkpoint", "run", "--agent learned"),
                                 ("--sealed", None, "a module:Class agent")):
        result = CliRunner().invoke(cli, ["evaluate", "--agent", "explorer", "--data", str(env_root), option, *([value] if value else [])])
        assert result.exit_code == 2 and result.output.strip().splitlines() == [f"Error: {option} goes with {owner} only"]


class Pacer:
    """Goes to the same receptacle again and again: never done, so only the budget ends its episodes (32 skills here)."""

    def __init__(self, action_names: list[str], rng: Any) -> None:
        self.nav = next(i for i, name in enumerate(action_names) if name.startswith("nav("))

    def reset(self, observation: dict[str, Any], info: dict[str, Any]) -> None:
        return None

    def act(self, observation: dict[str, Any]) -> int:
        return self.nav


def test_the_budget_is_the_skill_tables(env_episodes: list[Episode], tmp_path: Path) -> None:
    table = dataclasses.replace(DOMAIN, budget=3)
    long = [e for e in env_episodes if len(e.plan) > 3][:2]  # the stored plan needs more than the 3 skills the table allows
    log = RunLog(tmp_path / "log", RunSpec(agent="oracle", data="", dataset={}, langbench_version="test"))
    play_split("train", long, AgentPlayer(OracleAgent, "oracle"), log=log, domain=table)
    log.close()
    records = read_records(tmp_path / "log")
    assert len(records) == len(long) == 2
    for record in records:
        assert record.steps_taken == 3 and record.budget == 3 and record.end is EndReason.BUDGET and not record.success
        assert record.label is FailureLabel.BUDGET and record.explanation.startswith("All 3 skills ran out")
    short = [e for e in env_episodes if len(e.plan) <= 3][:2]
    result = play_split("train", short, AgentPlayer(OracleAgent, "oracle"), domain=table)
    assert [o.budget for o in result.outcomes] == [3, 3] and result.success_rate == 1.0
    assert result.efficiency == pytest.approx(sum(1 - len(e.plan) / 3 for e in short) / len(short))


def test_the_standard_budget_is_left_out_of_the_record(env_episodes: list[Episode], tmp_path: Path) -> None:
    log = RunLog(tmp_path / "log", RunSpec(agent="pacer", data="", dataset={}, langbench_version="test"))
    play_split("train", env_episodes[:1], AgentPlayer(Pacer, "pacer"), log=log)
    log.close()
    (record,) = read_records(tmp_path / "log")
    assert record.budget is None and record.steps_taken == DOMAIN.budget and record.end is EndReason.BUDGET
    assert '"budget":' not in (tmp_path / "log" / "trajectories.jsonl").read_text()  # the field, not the end reason's value


def test_run_json_repeats_the_run_with_config(env_root: Path, tmp_path: Path) -> None:
    first = CliRunner().invoke(cli, ["evaluate", "--agent", "random", "--seed", "5", "--data", str(env_root), "--max-episodes", "4",
                                     "--log-dir", str(tmp_path / "a"), "--json"], catch_exceptions=False)
    again = CliRunner().invoke(cli, ["evaluate", "--config", str(tmp_path / "a" / "run.json"), "--log-dir", str(tmp_path / "b"), "--json"],
                               catch_exceptions=False)
    assert again.exit_code == 0, again.output
    assert json.loads(again.output) == json.loads(first.output)
    assert read_run(tmp_path / "b").spec == read_run(tmp_path / "a").spec


def test_run_json_of_version_0_4_is_read() -> None:
    agent = RunFile.parse({"agent": "mine:Agent", "harder": False, "seed": 0, "privileged": False, "max_episodes": None,
                           "data": "/d", "dataset": {"train": "x"}, "langbench_version": "0.4.0"})
    assert agent.options == {} and agent.spec.sealed is False and agent.spec.name == "mine:Agent"  # from before sealing: not sealed
    model = RunFile.parse({"model": "m", "temperature": 0.5, "recorded": {
        "agent": "llm", "model": "m", "base_url": "http://h/v1", "protocol": "plan", "prompt_digest": "d", "prompt": None,
        "prompt_template": "t", "temperature": 0.5, "seed": 3, "max_tokens": None, "harder": True, "max_episodes": 2,
        "data": "/d", "dataset": {}, "langbench_version": "0.4.0", "spent": {"requests_sent": 4}}})
    assert model.options == {"model": "m", "temperature": 0.5} and model.spec.name == "m" and model.spec.seed == 3
    assert model.spec.model is not None and model.spec.model.protocol == "plan" and model.spec.harder and model.spec.spent == {"requests_sent": 4}
