"""Failure labels: each one produced by a scripted agent made to fail that way on a generated split."""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from langbench.runs.agents import OracleAgent
from langbench.env.env import LanguageRearrangementEnv
from langbench.runs.loop import play_split
from langbench.runs.player import AgentPlayer
from langbench.runs.spec import RunSpec
from langbench.runs.explorer import ExplorerAgent
from langbench.runs.failures import replay
from langbench.runs.runlog import RunLog, read_records
from langbench.runs.trajectory import EndReason, FailureLabel, TrajectoryRecord
from langbench.episodes import Episode
from langbench.pipeline.generate import GenerateSettings, generate_split
from langbench.episodes.splits import load_splits

Script = Callable[[Episode], list[str]]


@pytest.fixture(scope="module")
def conditional(tmp_path_factory: pytest.TempPathFactory) -> Path:
    directory = tmp_path_factory.mktemp("failures") / "conditional_instructions"
    generate_split(GenerateSettings(load_splits()["conditional_instructions"], episodes=2, seed=7, workers=1, shard_size=2), directory)
    return directory


class Scripted:
    """Runs the script's skills for the episode, then STOP (the test hands it the episodes, to read the one it plays)."""

    def __init__(self, action_names: list[str], episodes: dict[str, Episode], script: Script) -> None:
        self.episodes, self.script, self.queue = episodes, script, []
        self.index = {name: i for i, name in enumerate(action_names)}

    def reset(self, observation: dict[str, Any], info: dict[str, Any]) -> None:
        self.queue = list(reversed(self.script(self.episodes[info["episode_id"]])))

    def act(self, observation: dict[str, Any]) -> int:
        return self.index[self.queue.pop() if self.queue else "STOP"]


def run_log(directory: Path, agent: str) -> RunLog:
    return RunLog(directory, RunSpec(agent=agent, data="", dataset={}, langbench_version="test"))


def play(split: Path, family: str, script: Script, tmp_path: Path, harder: bool = False) -> TrajectoryRecord:
    """The record of the scripted agent on the split's first episode of `family`, written and read back through a run log."""
    episode = next(episode for episode in LanguageRearrangementEnv(split).episodes if episode.family == family)
    log = run_log(tmp_path / "log", "scripted")
    scripted = AgentPlayer(lambda names, rng: Scripted(names, {episode.episode_id: episode}, script), "scripted")
    play_split(episode.split, [episode], scripted, harder, log=log)
    log.close()
    (record,) = read_records(tmp_path / "log")
    return record


def carry(episode: Episode, obj_id: str, to: str) -> list[str]:
    """Skills that take one object to a receptacle, opening closed containers on the way."""
    obj = next(o for o in episode.objects if o.id == obj_id)
    shut = {r.name for r in episode.receptacles if r.kind == "container" and not r.opened}
    skills = [f"nav({obj.receptacle})", *([f"open({obj.receptacle})"] if obj.receptacle in shut else []), f"pick({obj.category})"]
    return [*skills, f"nav({to})", *([f"open({to})"] if to in shut else []), f"place({to})"]


def goal_target(episode: Episode) -> tuple[str, str]:
    """The category and receptacle of a single `(exists (?x - C) (on_top ?x R))` goal."""
    category, receptacle = re.search(r"\(\?x - (\w+)\) \(on_top \?x (\w+)\)", episode.goal_pddl).groups()  # type: ignore[union-attr]
    return category, receptacle


def instance(episode: Episode, category: str) -> str:
    return next(o.id for o in episode.objects if o.category == category)


def elsewhere(episode: Episode, *avoid: str) -> str:
    """A surface of the house other than `avoid` and other than where the goal's object lies."""
    return next(r.name for r in episode.receptacles if r.kind == "surface" and r.name not in avoid)


def test_never_found_target(small_train: Path, tmp_path: Path) -> None:
    record = play(small_train, "move_named_source", lambda e: [], tmp_path)
    obj, start, _ = nouns(small_train, record)
    assert record.label is FailureLabel.NEVER_FOUND_TARGET and record.end is EndReason.STOP
    assert record.explanation is not None and obj in record.explanation and f"on the {start}" in record.explanation


def instance_record_object(record: TrajectoryRecord) -> str:
    return next(fact.fact.split()[1] for fact in record.goal_facts)


def nouns(split: Path, record: TrajectoryRecord) -> tuple[str, str, str]:
    """(goal object id, the noun of where it starts, the noun of the goal's target) of a single-object record."""
    from langbench.env.dataset import EpisodeStore
    from langbench.world import load_catalogue

    catalogue = load_catalogue()
    episode = next(e for e in EpisodeStore([split]) if e.episode_id == record.episode_id)
    obj = instance_record_object(record)
    start = next(o.receptacle for o in episode.objects if o.id == obj)
    return obj, catalogue.receptacles[start].noun, catalogue.receptacles[goal_target(episode)[1]].noun


def test_stopped_early(small_train: Path, tmp_path: Path) -> None:
    record = play(small_train, "move_named_source", lambda e: e.plan[:-1], tmp_path)
    assert record.label is FailureLabel.STOPPED_EARLY and record.steps_taken == len(record.steps) == record.reference_steps
    obj, _, target = nouns(small_train, record)
    assert record.explanation == f"The agent said STOP after {record.steps_taken} skills with \u2018{obj} on the {target}\u2019 still false."


def test_budget(small_train: Path, tmp_path: Path) -> None:
    record = play(small_train, "move_named_source", lambda e: [*e.plan[:-1], *[e.plan[-2]] * 40], tmp_path)
    assert record.label is FailureLabel.BUDGET and record.end is EndReason.BUDGET and record.steps_taken == 32
    assert record.explanation is not None and "All 32 skills ran out" in record.explanation


def test_invalid_skill_names_the_precondition(small_train: Path, tmp_path: Path) -> None:
    record = play(small_train, "move_named_source", lambda e: ["place(sofa)"] * 40, tmp_path)
    assert record.label is FailureLabel.INVALID_SKILL and all(not step.valid for step in record.steps)
    assert record.explanation == "32 of 32 skills were invalid, most often place: hand empty (32 times)."


def test_invalid_skill_ends_a_harder_episode(small_train: Path, tmp_path: Path) -> None:
    record = play(small_train, "move_out_of_container", lambda e: ["nav(right_drawer)", "pick(plum)"], tmp_path, harder=True)
    assert record.label is FailureLabel.INVALID_SKILL and record.end is EndReason.INVALID and record.steps_taken == 2
    assert record.explanation == "step 2 (pick(plum)) was invalid (pick: container closed), which ends a harder episode."


def test_wrong_object(small_train: Path, tmp_path: Path) -> None:
    def stray(episode: Episode) -> list[str]:
        category, _ = goal_target(episode)
        other = next(o for o in episode.objects if o.category != category)
        return carry(episode, other.id, elsewhere(episode, other.receptacle))

    record = play(small_train, "move_named_source", stray, tmp_path)
    skills = [step.skill for step in record.steps]
    pick = next(i for i, skill in enumerate(skills) if skill.startswith("pick("))
    other = skills[pick][5:-1]
    assert record.label is FailureLabel.WRONG_OBJECT
    assert record.explanation == f"step {pick + 1} ({skills[pick]}) moved {other}_1, which the goal does not name."


def test_wrong_receptacle(small_train: Path, tmp_path: Path) -> None:
    def astray(episode: Episode) -> list[str]:
        category, target = goal_target(episode)
        obj = next(o for o in episode.objects if o.category == category)
        return carry(episode, obj.id, elsewhere(episode, target, obj.receptacle))

    record = play(small_train, "move_named_source", astray, tmp_path)
    assert record.label is FailureLabel.WRONG_RECEPTACLE
    obj, _, target = nouns(small_train, record)
    assert record.explanation is not None and f"put {obj} on the" in record.explanation and f"it asks for the {target}" in record.explanation


def test_partial(small_train: Path, tmp_path: Path) -> None:
    record = play(small_train, "swap_objects", lambda e: e.plan[:4], tmp_path)
    assert record.label is FailureLabel.PARTIAL
    assert record.explanation is not None and record.explanation.startswith("1 of 2 goal parts held at the end")


def test_disturbed(small_train: Path, tmp_path: Path) -> None:
    def undo(episode: Episode) -> list[str]:
        category, _ = goal_target(episode)
        return [*episode.plan, f"pick({category})"]

    record = play(small_train, "move_named_source", undo, tmp_path, harder=True)
    assert record.label is FailureLabel.DISTURBED and record.goal_facts[0].end is False
    obj, _, target = nouns(small_train, record)
    place = next(i for i, step in enumerate(record.steps) if step.skill.startswith("place("))
    assert record.explanation == (f"The goal part \u2018{obj} on the {target}\u2019 held after step {place + 1} "
                                  f"({record.steps[place].skill}) but not at the end.")


def test_a_harder_episode_without_stop_runs_out_of_budget(small_train: Path, tmp_path: Path) -> None:
    record = play(small_train, "swap_objects", lambda e: [*e.plan, *[e.plan[-2]] * 40], tmp_path, harder=True)
    assert record.label is FailureLabel.BUDGET and all(fact.end for fact in record.goal_facts if "on_top" in fact.fact)
    assert record.explanation == "The goal held, but all 32 skills ran out without the STOP the harder variant needs."


def test_wrong_branch(conditional: Path, tmp_path: Path) -> None:
    def other_branch(episode: Episode) -> list[str]:  # the door is shut, so the spoon must stay; move it instead
        return carry(episode, instance(episode, "spoon"), "right_counter")

    record = play(conditional, "conditional_open_starts_shut", other_branch, tmp_path)
    assert record.label is FailureLabel.WRONG_BRANCH
    assert record.explanation == "With \u2018the fridge closed\u2019 at the start, the agent did the other branch: \u2018spoon_1 on the right counter\u2019."


def test_a_success_gets_no_label(small_train: Path, conditional: Path, tmp_path: Path) -> None:
    for number, split in enumerate((small_train, conditional)):
        env = LanguageRearrangementEnv(split)
        log = run_log(tmp_path / str(number), "oracle")
        result = play_split(env.episodes[0].split, env.episodes, AgentPlayer(OracleAgent, "oracle"), log=log)
        log.close()
        records = read_records(tmp_path / str(number))
        assert len(records) == len(env.episodes) and all(r.success and r.end is EndReason.SUCCESS for r in records)
        assert all(r.label is None and r.explanation is None for r in records) and result.failures() == {}


def test_replay_matches_the_env(small_train: Path) -> None:
    env = LanguageRearrangementEnv(small_train, privileged=True)
    for index, episode in enumerate(env.episodes):
        env.reset(options={"episode_index": index})
        for skill in episode.plan:
            env.step(env.action_names.index(skill))
        assert replay(env.compiled.initial, env.compiled.symbols, episode.plan)[-1] == env.facts()


def test_explorer_labels_agree_with_a_reading_of_its_trajectories(tmp_path_factory: pytest.TempPathFactory, tmp_path: Path) -> None:
    root = tmp_path_factory.mktemp("explorer")
    for split in ("context", "rephrasing"):
        generate_split(GenerateSettings(load_splits()[split], episodes=6, seed=3, workers=1, shard_size=6), root / split)
    labels = []
    for split in ("context", "rephrasing"):
        env = LanguageRearrangementEnv(root / split)
        log = run_log(tmp_path / split, "explorer")
        play_split(split, env.episodes, AgentPlayer(ExplorerAgent, "explorer"), log=log)
        log.close()
        episodes = {e.episode_id: e for e in env.episodes}
        for record in read_records(tmp_path / split):
            labels.append(record.label)
            check_reading(record, episodes[record.episode_id])
    assert FailureLabel.NEVER_FOUND_TARGET in labels and None in labels  # the explorer cannot read context, and solves some


def check_reading(record: TrajectoryRecord, episode: Episode) -> None:
    """What the steps themselves say, read without the labeller: where the robot went, what it said last, what held."""
    skills = [step.skill for step in record.steps]
    visited = {skill[4:-1] for skill in skills if skill.startswith("nav(")}
    named = set(re.findall(r"\?\w+ - (\w+)", episode.goal_pddl))
    sources = {o.receptacle for o in episode.objects if o.category in named}
    ended_false = [fact for fact in record.goal_facts if not fact.end]
    if record.success:
        assert record.label is None and record.end is EndReason.SUCCESS
    elif record.label is FailureLabel.NEVER_FOUND_TARGET:
        assert not visited & sources, (visited, sources)
    elif record.label is FailureLabel.STOPPED_EARLY:
        assert skills[-1] == "STOP" and len(skills) < 32
    elif record.label is FailureLabel.BUDGET:
        assert len(skills) == 32 and "STOP" not in skills
    elif record.label is FailureLabel.PARTIAL:
        assert any(fact.end for fact in record.goal_facts) and ended_false
    elif record.label is FailureLabel.INVALID_SKILL:
        assert 2 * sum(not step.valid for step in record.steps) >= len(skills)
    else:
        assert record.label in {FailureLabel.WRONG_OBJECT, FailureLabel.WRONG_RECEPTACLE, FailureLabel.DISTURBED}
        assert any(skill.startswith("place(") for skill in skills)
