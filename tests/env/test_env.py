"""The Gymnasium contract: check_env for both ids, seeded determinism, the stored plans replayed, the reward."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from langbench.domain import parse_skill
from langbench.env import ENV_IDS, LanguageRearrangementEnv, action_space_names
from langbench.env.env import INVALID_PENALTY, STEP_PENALTY, SUBGOAL_REWARD, SUCCESS_REWARD
from langbench.env.observe import Door
from langbench.env.state import Failure
from langbench.episodes import Episode
from langbench.errors import LangbenchError
from langbench.domain import DOMAIN
from langbench.world import load_catalogue


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_check_env_passes(env_id: str, env_split: Path) -> None:
    env = gym.make(env_id, data=env_split)
    check_env(env.unwrapped)
    env.close()


def test_action_space_is_every_parameterization_then_stop() -> None:
    catalogue = load_catalogue()
    names = action_space_names(catalogue)
    receptacles, containers = len(catalogue.receptacles), sum(r.opens for r in catalogue.receptacles.values())
    assert len(names) == len(set(names)) == 2 * receptacles + len(catalogue.categories) + 2 * containers + 1
    assert names[-1] == "STOP"
    assert {parse_skill(name)[0] for name in names[:-1]} == {"nav", "pick", "place", "open", "close"}
    assert "pick(mug)" in names and "open(fridge)" in names and "open(sink)" not in names


def test_seeded_reset_is_deterministic(env_split: Path) -> None:
    env = LanguageRearrangementEnv(env_split)
    firsts = []
    for seed in range(6):
        observation, info = env.reset(seed=seed)
        again, info_again = env.reset(seed=seed)
        assert info == info_again
        assert observation["instruction"] == again["instruction"] and observation["feedback"] == again["feedback"]
        firsts.append(info["episode_id"])
    assert len(set(firsts)) > 1, "different seeds should draw different episodes"
    trajectories = []
    for _ in range(2):
        env.reset(seed=3)
        env.action_space.seed(3)
        trajectories.append([env.step(env.action_space.sample())[1:4] for _ in range(10)])
    assert trajectories[0] == trajectories[1]


def expected_return(episode: Episode, harder: bool) -> float:
    steps = len(episode.plan) + (1 if harder else 0)
    return SUCCESS_REWARD + SUBGOAL_REWARD * len(episode.subgoals) - STEP_PENALTY * steps


@pytest.mark.parametrize("harder", [False, True])
def test_every_stored_plan_succeeds_with_the_expected_reward(env_split: Path, env_episodes: list[Episode], harder: bool) -> None:
    env = LanguageRearrangementEnv(env_split, harder=harder, privileged=True)
    for index, episode in enumerate(env_episodes):
        _, info = env.reset(options={"episode_index": index})
        assert info["plan"] == tuple(episode.plan) and info["subgoals"] == tuple(map(tuple, episode.subgoals)) and info["goal"] == episode.goal
        skills = [*episode.plan, "STOP"] if harder else episode.plan
        total, done = 0.0, False
        for number, skill in enumerate(skills, start=1):
            assert not done, f"{episode.episode_id}: ended before {skill}"
            _, reward, terminated, truncated, step_info = env.step(env.action_names.index(skill))
            total += reward
            assert not step_info["invalid"] and not truncated
            done = terminated
        assert done and step_info["success"], episode.episode_id
        assert step_info["subgoals_reached"] == len(episode.subgoals)
        assert total == pytest.approx(expected_return(episode, harder)), episode.episode_id


def test_invalid_skill_is_a_penalised_no_op_in_the_standard_variant(env_split: Path) -> None:
    env = LanguageRearrangementEnv(env_split)
    before, _ = env.reset(seed=0)
    after, reward, terminated, truncated, info = env.step(env.action_names.index("place(sofa)"))
    assert reward == pytest.approx(-INVALID_PENALTY - STEP_PENALTY)
    assert not terminated and not truncated and info["invalid"] and info["failure"] is Failure.HAND_EMPTY
    for key in ("location", "holding"):
        assert after[key] == before[key]
    assert np.array_equal(after["visible"], before["visible"]) and np.array_equal(after["opened"], before["opened"])
    assert after["feedback"] == "You are at the start. place(sofa) failed: you hold nothing."


def test_harder_variant_ends_on_invalid_and_needs_stop(env_split: Path, env_episodes: list[Episode]) -> None:
    env = LanguageRearrangementEnv(env_split, harder=True)
    env.reset(options={"episode_index": 0})
    _, _, terminated, _, info = env.step(env.action_names.index("place(sofa)"))
    assert terminated and info["invalid"] and not info["success"]
    env.reset(options={"episode_index": 0})
    _, reward, terminated, _, info = env.step(env.action_names.index("STOP"))
    assert terminated and not info["success"] and reward == pytest.approx(-STEP_PENALTY)


def test_thirty_two_steps_truncate(env_split: Path) -> None:
    env = LanguageRearrangementEnv(env_split)
    env.reset(seed=1)
    nav = env.action_names.index("nav(sofa)")
    ends = [env.step(nav)[2:4] for _ in range(DOMAIN.budget)]
    assert ends[-1] == (False, True) and all(end == (False, False) for end in ends[:-1])


def test_feedback_describes_what_the_robot_sees(env_split: Path, env_episodes: list[Episode]) -> None:
    env = LanguageRearrangementEnv(env_split)
    catalogue = load_catalogue()
    first_nav = [next((parse_skill(skill)[1] for skill in e.plan if skill.startswith("nav(")), None) for e in env_episodes]
    index = next(i for i, r in enumerate(first_nav)  # the walk must not already end the episode (a go-to goal)
                 if r is not None and catalogue.receptacles[r].kind.value != "container" and len(env_episodes[i].plan) > 1)
    episode, source = env_episodes[index], first_nav[index]
    assert source is not None
    env.reset(options={"episode_index": index})
    observation = env.step(env.action_names.index(f"nav({source})"))[0]
    assert observation["feedback"].startswith(f"You are at the {catalogue.receptacles[source].noun}. ")
    assert " to its right. You see " in observation["feedback"] or "beside it. You see " in observation["feedback"]
    here = {obj.category for obj in episode.objects if obj.receptacle == source}
    assert all(catalogue.categories[c].noun in observation["feedback"] for c in here)
    absent = next(c for c in catalogue.categories if c not in here)
    observation = env.step(env.action_names.index(f"pick({absent})"))[0]
    assert observation["feedback"].endswith(f"pick({absent}) failed: no {catalogue.categories[absent].noun} here.")
    visible = {name for i, name in enumerate(catalogue.categories) if observation["visible"][i]}
    assert visible == here


def test_closed_containers_hide_their_contents(env_split: Path) -> None:
    env = LanguageRearrangementEnv(env_split)
    env.reset(options={"episode_index": 0})
    closed = env.step(env.action_names.index("nav(fridge)"))[0]
    assert closed["feedback"].startswith("You are at the fridge. ") and closed["feedback"].endswith(" The fridge is closed.")
    assert not closed["visible"].any() and closed["opened"][0] == Door.CLOSED
    opened = env.step(env.action_names.index("open(fridge)"))[0]
    assert opened["opened"][0] == Door.OPEN and "The fridge is open." in opened["feedback"] and "closed" not in opened["feedback"]


def test_rgb_observation(env_split: Path) -> None:
    env = LanguageRearrangementEnv(env_split, rgb=True)
    first, _ = env.reset(seed=0)
    assert first["rgb"].shape == (336, 336, 3) and first["rgb"].dtype == np.uint8  # the vision-language default
    frames = [env.step(env.action_names.index(f"nav({name})"))[0]["rgb"] for name in ("sink", "sofa")]
    assert env.observation_space.contains(env.step(0)[0])
    assert not np.array_equal(frames[0], frames[1]) and frames[0].std() > 5
    env.reset(options={"episode_index": 0})
    for skill in ("nav(fridge)", "close(fridge)", "open(fridge)", "pick(apple)", "nav(sofa)", "STOP"):
        observation = env.step(env.action_names.index(skill))[0]
        env._image = None  # drop the cached frame: a fresh render must match what the step returned
        assert np.array_equal(observation["rgb"], env._frame()), skill
    env.close()


def test_rgb_size_reaches_the_frame_through_gym_make(env_split: Path) -> None:
    env = gym.make(ENV_IDS[0], data=env_split, rgb=True, rgb_size=128)  # the size learned policies train on
    observation, _ = env.reset(seed=0)
    assert observation["rgb"].shape == (128, 128, 3) and env.observation_space["rgb"].shape == (128, 128, 3)
    assert env.observation_space.contains(env.step(0)[0])
    env.close()
    for bad in (8, 12.5):
        with pytest.raises(LangbenchError, match="rgb_size"):
            LanguageRearrangementEnv(env_split, rgb=True, rgb_size=bad)  # type: ignore[arg-type]


def test_missing_dataset_is_a_langbench_error(tmp_path: Path) -> None:
    with pytest.raises(LangbenchError, match="dataset"):
        LanguageRearrangementEnv(tmp_path / "nowhere")


def test_vectorised_envs_batch_language_observations(env_split: Path) -> None:
    envs = gym.make_vec(ENV_IDS[0], num_envs=2, vectorization_mode="sync", data=env_split)
    observation, _ = envs.reset(seed=0)
    assert len(observation["instruction"]) == 2 and observation["visible"].shape == (2, 33)
    envs.action_space.seed(0)
    for _ in range(40):  # past the 32-step limit: autoreset must take over
        observation, rewards, _, _, _ = envs.step(envs.action_space.sample())
    assert rewards.shape == (2,) and all(text.startswith("You are at") for text in observation["feedback"])
    envs.close()


def test_only_a_privileged_env_hands_out_the_solution(env_split: Path) -> None:
    env = LanguageRearrangementEnv(env_split)
    observation, info = env.reset(options={"episode_index": 0})
    assert set(info) == {"episode_id", "split", "skills", "feedback"}
    assert info["skills"] == env.action_names and info["feedback"] == observation["feedback"]
    _, _, _, _, step_info = env.step(env.action_names.index("pick(apple)"))
    assert "plan" not in step_info and "pick(apple) failed" in step_info["feedback"]


def _bystander(episode: Episode) -> tuple[str, str, str]:
    """(object id, where it lies, another surface) for an object of a category the goal and instruction never name."""
    catalogue = load_catalogue()
    named = set(episode.binding.values())
    surfaces = [r.name for r in episode.receptacles if r.kind == "surface"]
    for obj in sorted(episode.objects, key=lambda o: o.id):
        kinds = catalogue.supertypes[obj.category][:2]  # the category and its group: what a goal could quantify over
        if obj.category not in named and not any(kind in episode.goal_pddl for kind in kinds) and obj.receptacle in surfaces:
            same = [o for o in episode.objects if o.category == obj.category and o.receptacle == obj.receptacle]
            if min(o.id for o in same) == obj.id:  # pick() takes the smallest id
                return obj.id, obj.receptacle, next(s for s in surfaces if s != obj.receptacle)
    raise AssertionError("no bystander object")


@pytest.mark.parametrize("put_back", [False, True])
def test_harder_fails_an_agent_that_moves_an_object_the_goal_does_not_name(env_split: Path, env_episodes: list[Episode], put_back: bool) -> None:
    index = next(i for i, e in enumerate(env_episodes) if any(s.startswith("pick(") for s in e.plan))
    episode = env_episodes[index]
    obj, lies, elsewhere = _bystander(episode)
    category = next(o.category for o in episode.objects if o.id == obj)
    detour = [f"nav({lies})", f"pick({category})", f"nav({elsewhere if not put_back else lies})", f"place({elsewhere if not put_back else lies})"]
    for harder in (False, True):
        env = LanguageRearrangementEnv(env_split, harder=harder)
        env.reset(options={"episode_index": index})
        info: dict = {}
        for skill in [*detour, *episode.plan, *(["STOP"] if harder else [])]:
            _, _, terminated, _, info = env.step(env.action_names.index(skill))
            assert not info["invalid"], skill
            if skill == detour[1]:
                assert info["disturbed"] == (obj,)  # held counts as moved
        assert terminated and info["disturbed"] == (() if put_back else (obj,))
        assert info["success"] == (put_back or not harder)  # the standard variant ends on the goal alone
