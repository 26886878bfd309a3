"""Each evaluation split tests what it exists to test (issue 13), shown on generated splits, not picked examples.

Conditional: a container's door is unknown to the agent until it stands at that container (symbolic
view, feedback and camera). Spatial: the target receptacle is named only by its relation, the
relation picks exactly one receptacle of that house, and the robot reads the same neighbours off
the observation. Referring expressions and context: single-object rearrangements that never say where the object lies.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from langbench.domain import parse_skill
from langbench.env import LanguageRearrangementEnv
from langbench.env.dataset import EpisodeStore
from langbench.runs.explorer import ExplorerAgent
from langbench.env.observe import Door
from langbench.episodes import Episode
from langbench.pipeline.generate import GenerateSettings, generate_split
from langbench.episodes.splits import load_splits
from langbench.world import load_catalogue
from langbench.world.layout import wall_neighbours
from tests.playing import play

SPLITS = ("conditional_instructions", "spatial_relationships", "referring_expressions", "context")
EPISODES = 16
RELATION = re.compile(r"\b(surface|container) to the (left|right) of the ([a-zA-Z ]+?)(?=[.,;?!]| and | over )")


@pytest.fixture(scope="module")
def splits(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("fidelity")
    specs = load_splits()
    for name in SPLITS:
        generate_split(GenerateSettings(specs[name], episodes=EPISODES, seed=3, workers=1, shard_size=EPISODES), root / name)
    return {name: root / name for name in SPLITS}


def episodes(directory: Path) -> list[Episode]:
    return list(EpisodeStore([directory]))


def layout(episode: Episode) -> dict[str, tuple[str | None, str | None]]:
    return wall_neighbours({r.name: (r.position[0], r.position[1], r.yaw) for r in episode.receptacles})


def test_a_container_door_is_unknown_until_the_robot_stands_at_it(splits: dict[str, Path]) -> None:
    env = LanguageRearrangementEnv(splits["conditional_instructions"])
    catalogue = load_catalogue()
    containers = [name for name, r in catalogue.receptacles.items() if r.opens]
    seen_open = set()
    for index, episode in enumerate(episodes(splits["conditional_instructions"])):
        container = episode.binding["container"]
        started_open = next(r.opened for r in episode.receptacles if r.name == container)
        observation, _ = env.reset(options={"episode_index": index})
        elsewhere = [r.name for r in episode.receptacles if r.name != container]
        for step in [None, *elsewhere]:
            if step is not None:
                observation = env.step(env.action_names.index(f"nav({step})"))[0]
            known = [name for name, door in zip(containers, observation["opened"]) if door != Door.UNKNOWN]
            assert known == ([step] if step in containers else []), (episode.episode_id, step, known)
            assert f"{catalogue.receptacles[container].noun} is" not in observation["feedback"].lower()
        observation = env.step(env.action_names.index(f"nav({container})"))[0]
        door = observation["opened"][containers.index(container)]
        assert door == (Door.OPEN if started_open else Door.CLOSED)
        assert f"The {catalogue.receptacles[container].noun} is {'open' if started_open else 'closed'}." in observation["feedback"]
        seen_open.add(started_open)
    assert seen_open == {True, False}  # both branches occur in the split


def test_the_camera_shows_a_door_only_at_its_container(splits: dict[str, Path]) -> None:
    episode = episodes(splits["conditional_instructions"])[0]
    container = episode.binding["container"]
    beside = [n for n in layout(episode)[container] if n is not None][0]  # the container is in view from here
    frames: dict[tuple[str, bool], np.ndarray] = {}
    for door_open in (False, True):
        flipped = episode.model_copy(update={"receptacles": [
            r.model_copy(update={"opened": door_open}) if r.name == container else r for r in episode.receptacles
        ]})
        env = LanguageRearrangementEnv([flipped], rgb=True)
        frames["start", door_open] = env.reset(options={"episode_index": 0})[0]["rgb"]
        frames[beside, door_open] = env.step(env.action_names.index(f"nav({beside})"))[0]["rgb"]
        frames[container, door_open] = env.step(env.action_names.index(f"nav({container})"))[0]["rgb"]
        env.close()
    assert np.array_equal(frames["start", False], frames["start", True])
    assert np.array_equal(frames[beside, False], frames[beside, True])
    assert not np.array_equal(frames[container, False], frames[container, True])


def test_explorer_looks_before_choosing_a_branch(splits: dict[str, Path]) -> None:
    env = LanguageRearrangementEnv(splits["conditional_instructions"])
    agent = ExplorerAgent(env.action_names, np.random.default_rng(0))
    successes = 0
    for index, episode in enumerate(episodes(splits["conditional_instructions"])):
        observation, info = env.reset(options={"episode_index": index})
        agent.reset(observation, info)
        first = env.action_names[agent.act(observation)]
        assert first == f"nav({episode.binding['container']})"
        observation, _, done, truncated, step = env.step(env.action_names.index(first))
        while not (done or truncated):
            observation, _, done, truncated, step = env.step(agent.act(observation))
        successes += step["success"]
    assert successes == EPISODES


def test_spatial_targets_are_named_only_by_a_relation_that_picks_one_receptacle(splits: dict[str, Path]) -> None:
    catalogue = load_catalogue()
    nouns = {name: r.noun for name, r in catalogue.receptacles.items()}
    families = set()
    for episode in episodes(splits["spatial_relationships"]):
        target = episode.binding["target"]
        families.add(episode.family)
        assert [parse_skill(s)[0] for s in episode.plan] == ["nav", "pick", "nav", "place"] and episode.plan[-1] == f"place({target})"
        assert not re.search(rf"\b{re.escape(nouns[target])}\b", episode.instruction, re.IGNORECASE), episode.instruction
        relations = RELATION.findall(episode.instruction)
        assert len(relations) == 1, episode.instruction
        kind, side, anchor_noun = relations[0]
        anchors = [name for name, noun in nouns.items() if noun == anchor_noun and name in layout(episode)]
        assert len(anchors) == 1, episode.instruction
        picked = [
            r.name for r in episode.receptacles
            if r.kind == kind and layout(episode)[anchors[0]][0 if side == "left" else 1] == r.name
        ]
        assert picked == [target], (episode.instruction, picked)
    assert len(families) == 2


def test_feedback_at_a_receptacle_names_its_neighbours_as_grounding_sees_them(splits: dict[str, Path]) -> None:
    from langbench.scenes import house_library, receptacle_neighbours

    catalogue = load_catalogue()
    houses = {house.house_id: house for house in house_library(catalogue)}
    env = LanguageRearrangementEnv(splits["spatial_relationships"])
    index_of = {name: i + 1 for i, name in enumerate(catalogue.receptacles)}
    for index, episode in enumerate(episodes(splits["spatial_relationships"])):
        truth = receptacle_neighbours(houses[episode.house_id])  # what grounding used
        assert layout(episode) == truth
        env.reset(options={"episode_index": index})
        for name, (left, right) in truth.items():
            observation = env.step(env.action_names.index(f"nav({name})"))[0]
            assert (observation["left"], observation["right"]) == (index_of.get(left, 0), index_of.get(right, 0))
            on_left = "nothing" if left is None else f"the {catalogue.receptacles[left].noun}"
            on_right = "nothing" if right is None else f"the {catalogue.receptacles[right].noun}"
            expected = "Nothing stands beside it." if left is None and right is None else f"{on_left.capitalize()} stands to its left and {on_right} to its right."
            assert expected in observation["feedback"]


def test_explorer_resolves_a_relation_by_reading_neighbours(splits: dict[str, Path]) -> None:
    env = LanguageRearrangementEnv(splits["spatial_relationships"])
    agent = ExplorerAgent(env.action_names, np.random.default_rng(0))
    assert sum(play(env, agent, index)[0] for index in range(len(env.episodes))) == EPISODES


@pytest.mark.parametrize("split", ["referring_expressions", "context"])
def test_referring_and_context_episodes_are_single_object_rearrangements(splits: dict[str, Path], split: str) -> None:
    catalogue = load_catalogue()
    for episode in episodes(splits[split]):
        obj, target = episode.binding["object"], episode.binding["target"]
        assert [parse_skill(s) for s in episode.plan][1:] == [("pick", obj), ("nav", target), ("place", target)]
        assert episode.goal_pddl == f"(exists (?x - {obj}) (on_top ?x {target}))"
        assert not re.search(rf"\b{re.escape(catalogue.categories[obj].noun)}\b", episode.instruction, re.IGNORECASE)


@pytest.mark.parametrize("split", ["referring_expressions", "context"])
def test_referring_and_context_instructions_never_name_where_the_object_lies(splits: dict[str, Path], split: str) -> None:
    """No receptacle holding a goal object at the start is named, in any phrasing; the target is the only one named."""
    catalogue = load_catalogue()
    for episode in episodes(splits[split]):
        obj, target = episode.binding["object"], episode.binding["target"]
        sources = {o.receptacle for o in episode.objects if o.category == obj}
        named = {r for r, receptacle in catalogue.receptacles.items()
                 if re.search(rf"\b{re.escape(receptacle.noun)}\b", episode.instruction, re.IGNORECASE)}
        assert sources and not named & sources, (episode.instruction, sources)
        assert named == {target}, (episode.instruction, named)


def test_nothing_away_from_the_container_tells_open_from_closed(splits: dict[str, Path]) -> None:
    """The same episode with the container's door flipped looks the same until the robot stands at it."""
    for episode in episodes(splits["conditional_instructions"]):
        container = episode.binding["container"]
        twins = [episode, episode.model_copy(update={"receptacles": [
            r.model_copy(update={"opened": not r.opened}) if r.name == container else r for r in episode.receptacles
        ]})]
        route = [r.name for r in episode.receptacles if r.name != container]
        views = []
        for twin in twins:
            env = LanguageRearrangementEnv([twin])
            seen = [env.reset(options={"episode_index": 0})[0]]
            seen += [env.step(env.action_names.index(f"nav({name})"))[0] for name in route]
            views.append(seen)
        for a, b in zip(*views):
            assert a["feedback"] == b["feedback"]
            assert all(np.array_equal(a[key], b[key]) for key in ("location", "holding", "visible", "opened", "left", "right"))
