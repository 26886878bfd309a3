"""RL-ready observations: fixed-shape arrays, sound action masks, the registered step budget, async vector envs."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env

import langbench.env  # noqa: F401  (registers the ids)
from langbench.env import ENV_IDS, LanguageRearrangementEnv
from langbench.env.wrappers import UNKNOWN, TokenObservation, Vocabulary, observer_lexicon, words
from langbench.domain import DOMAIN
from langbench.world import load_catalogue


def test_the_registered_specs_carry_the_step_budget() -> None:
    for env_id in ENV_IDS:
        assert gym.spec(env_id).max_episode_steps == DOMAIN.budget


@pytest.mark.filterwarnings("ignore:.*is different from the unwrapped version")
def test_stable_baselines3_accepts_the_wrapped_env(env_split: Path) -> None:
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_checker import check_env

    wrapped = TokenObservation(gym.make(ENV_IDS[0], data=env_split))
    check_env(wrapped)
    gym_check_env(TokenObservation(gym.make(ENV_IDS[1], data=env_split)), skip_render_check=True)
    model = PPO("MultiInputPolicy", wrapped, n_steps=16, batch_size=16, n_epochs=1)  # a TypeError on the raw Text spaces
    observation, _ = wrapped.reset(seed=0)
    assert wrapped.action_space.contains(model.predict(observation)[0].item())


def test_observations_are_fixed_shape_arrays_of_what_the_agent_perceives(env_split: Path) -> None:
    env = TokenObservation(LanguageRearrangementEnv(env_split))
    observation, _ = env.reset(seed=3)
    assert set(observation) == {"instruction", "feedback", "location", "holding", "visible", "opened", "left", "right", "visited", "last_action"}
    assert env.observation_space.contains(observation)
    instruction = env.unwrapped.episode.instruction
    assert list(observation["instruction"][: len(words(instruction))]) == [env.encoder.vocabulary.index[w] for w in words(instruction)]
    assert observation["last_action"] == len(env.unwrapped.action_names)  # no skill yet
    nav = env.unwrapped.action_names.index(env.unwrapped.episode.plan[0])
    after, *_ = env.step(nav)
    assert after["last_action"] == nav and after["visited"][after["location"]] == 1 and env.observation_space.contains(after)


def test_unknown_words_share_one_id_and_feedback_words_are_all_known(env_split: Path) -> None:
    catalogue = load_catalogue()
    vocabulary = Vocabulary.build(["move the apple to the sink"], observer_lexicon(catalogue))
    assert list(vocabulary.encode("relocate the apple", 4)) == [UNKNOWN, vocabulary.index["the"], vocabulary.index["apple"], 0]
    env = TokenObservation(LanguageRearrangementEnv(env_split), vocabulary)
    rng = np.random.default_rng(0)
    for episode in range(5):
        observation, _ = env.reset(options={"episode_index": episode})
        for _ in range(20):
            assert UNKNOWN not in observation["feedback"], env.unwrapped._feedback
            observation, _, terminated, truncated, _ = env.step(int(rng.integers(env.action_space.n)))
            if terminated or truncated:
                break


def test_the_mask_rules_out_only_invalid_skills_and_never_the_plans(env_split: Path) -> None:
    env = TokenObservation(LanguageRearrangementEnv(env_split, privileged=True))
    twin = LanguageRearrangementEnv(env_split)
    rng = np.random.default_rng(1)
    ruled_out = 0
    for episode in range(len(env.unwrapped.episodes)):
        _, info = env.reset(options={"episode_index": episode})
        for skill in info["plan"]:  # every optimal skill is allowed where the plan takes it
            action = env.unwrapped.action_names.index(skill)
            assert env.action_masks()[action], (episode, skill)
            env.step(action)
        history: list[int] = []
        env.reset(options={"episode_index": episode})
        for _ in range(25):  # each ruled-out skill, tried in a twin at the same state, is invalid
            mask = env.action_masks()
            for action in np.flatnonzero(~mask)[:6]:
                twin.reset(options={"episode_index": episode})
                for done in history:
                    twin.step(done)
                assert twin.step(int(action))[4]["invalid"], env.unwrapped.action_names[action]
                ruled_out += 1
            action = int(rng.choice(np.flatnonzero(mask)))
            history.append(action)
            if any(env.step(action)[2:4]):
                break
    assert ruled_out > 100


@pytest.mark.parametrize("shared_memory", [True, False])
def test_the_async_vector_env_delivers_the_instructions(env_split: Path, shared_memory: bool) -> None:
    kwargs = {"data": str(env_split)}
    asynchronous = gym.make_vec(ENV_IDS[0], num_envs=2, vectorization_mode="async", vector_kwargs={"shared_memory": shared_memory}, **kwargs)
    synchronous = gym.make_vec(ENV_IDS[0], num_envs=2, vectorization_mode="sync", **kwargs)
    try:
        seen: set[str] = set()
        for seed in (0, 5):
            got, _ = asynchronous.reset(seed=seed)
            expected, _ = synchronous.reset(seed=seed)
            assert tuple(got["instruction"]) == tuple(expected["instruction"]) and all(got["instruction"])
            seen.update(got["instruction"])
            for _ in range(3):
                actions = np.array([0, 1])
                got = asynchronous.step(actions)[0]
                expected = synchronous.step(actions)[0]
                assert tuple(got["feedback"]) == tuple(expected["feedback"]) and all(got["feedback"])
        assert len(seen) > 1  # the instructions follow the episodes, not the first reset
    finally:
        asynchronous.close()
        synchronous.close()
