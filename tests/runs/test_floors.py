"""Floors and probes (issue 34): what a split gives to an agent that ignores the skill it tests, on generated splits."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from langbench.env import LanguageRearrangementEnv
from langbench.env.dataset import EpisodeStore
from langbench.runs.explorer import ExplorerAgent
from langbench.runs.floors import PROBES, SKILL_PROBES, probes_for, split_floor
from langbench.runs.probes import DoorProbe, OneEachProbe
from langbench.episodes import Episode
from langbench.episodes.splits import load_splits
from langbench.pipeline.generate import GenerateSettings, generate_split
from langbench.world import load_catalogue
from langbench.world.layout import wall_neighbours
from tests.playing import play

SPATIAL = 120
RELATION = re.compile(r"\b(?:surface|container) to the (left|right) of the ([a-zA-Z ]+?)(?=[.,;?!]| and | over )")


@pytest.fixture(scope="module")
def spatial(tmp_path_factory: pytest.TempPathFactory) -> list[Episode]:
    root = tmp_path_factory.mktemp("floors")
    generate_split(GenerateSettings(load_splits()["spatial_relationships"], episodes=SPATIAL, seed=3, workers=1, shard_size=SPATIAL), root / "s")
    return list(EpisodeStore([root / "s"]))


@pytest.mark.parametrize("harder", [False, True], ids=["standard", "harder"])
def test_a_direction_blind_rule_scores_at_most_a_coin_flip_on_spatial(spatial: list[Episode], harder: bool) -> None:
    floor = split_floor("spatial_relationships", spatial, harder=harder)
    assert set(floor.scores) == {"blind_left", "blind_right"}
    assert floor.success_rate <= 0.55, floor.to_json()
    # at every anchor both neighbours fit, and exactly one is the target: the two sides share the episodes
    assert floor.scores["blind_left"] + floor.scores["blind_right"] == pytest.approx(1.0), floor.to_json()


def test_every_spatial_anchor_has_two_neighbours_that_fit_the_words(spatial: list[Episode]) -> None:
    nouns = {name: r.noun for name, r in load_catalogue().receptacles.items()}
    for episode in spatial:
        target, kinds = episode.binding["target"], {r.name: r.kind for r in episode.receptacles}
        layout = wall_neighbours({r.name: (r.position[0], r.position[1], r.yaw) for r in episode.receptacles})
        side, anchor_noun = RELATION.search(episode.instruction).groups()  # type: ignore[union-attr]
        left, right = layout[next(name for name, noun in nouns.items() if noun == anchor_noun)]
        assert (left if side == "left" else right) == target, episode.instruction
        other = right if side == "left" else left
        assert other is not None and kinds[other] == kinds[target], episode.instruction
        assert other not in episode.binding.values(), episode.instruction  # not the source: the words leave it open


def test_ignoring_all_fails_where_the_goal_covers_more_than_one(all_x_root: Path) -> None:
    episodes = list(EpisodeStore([all_x_root / "multiple_objects"]))
    env = LanguageRearrangementEnv(episodes, harder=True)
    for name, factory in (("explorer", ExplorerAgent), ("one_each", OneEachProbe)):
        agent = factory(env.action_names, np.random.default_rng(0))
        for index, episode in enumerate(episodes):
            success, _ = play(env, agent, index)
            if name == "one_each" and episode.goal_instances > 1:
                assert not success, episode.instruction
            if name == "explorer":
                assert success, episode.instruction


def test_the_door_probe_flips_every_door_then_stops(env_episodes: list[Episode]) -> None:
    env = LanguageRearrangementEnv(env_episodes, harder=True)  # runs to STOP whatever the goal
    agent = DoorProbe(env.action_names, np.random.default_rng(0))
    for index, episode in enumerate(env_episodes):
        observation, info = env.reset(options={"episode_index": index})
        agent.reset(observation, info)
        started = {name: ("opened", name) in env.facts() for name in agent.containers}
        skills, done, truncated = [], False, False
        while not (done or truncated):
            skills.append(env.action_names[agent.act(observation)])
            observation, _, done, truncated, _ = env.step(env.action_names.index(skills[-1]))
        assert skills[-1] == "STOP" and len(skills) == 2 * len(agent.containers) + 1, skills
        assert {name: ("opened", name) in env.facts() for name in agent.containers} == {n: not was for n, was in started.items()}


def test_every_packaged_split_has_its_probes() -> None:
    assert set(SKILL_PROBES) == set(load_splits())
    assert all(name in PROBES for split in SKILL_PROBES for name in probes_for(split))
    assert probes_for("a_users_split") == ("sweep", "doors")


def test_ignoring_the_condition_is_right_in_exactly_half_the_conditional_episodes(tmp_path: Path) -> None:
    """Twin families (one starts open, one shut) and the mix's exact shares: each branch is the right one in half."""
    generate_split(GenerateSettings(load_splits()["conditional_instructions"], episodes=16, seed=4, workers=1, shard_size=16), tmp_path / "c")
    episodes = list(EpisodeStore([tmp_path / "c"]))
    started_open = [next(r.opened for r in e.receptacles if r.name == e.binding["container"]) for e in episodes]
    assert sum(started_open) == len(episodes) // 2
    for harder in (False, True):
        floor = split_floor("conditional_instructions", episodes, harder=harder)
        assert floor.scores == {"first_branch": 0.5, "second_branch": 0.5}, floor.to_json()
