"""The env's contract after an episode ends, at the edges of its action space and around reset() and close()."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

from langbench.env import ENV_IDS, LanguageRearrangementEnv
from langbench.episodes import Episode
from langbench.errors import LangbenchError
from langbench.domain import DOMAIN


def play_plan(env: Any, episode: Episode, stop: bool) -> tuple[bool, bool, dict[str, Any]]:
    names = env.unwrapped.action_names
    for skill in [*episode.plan, *(["STOP"] if stop else [])]:
        _, _, terminated, truncated, info = env.step(names.index(skill))
    return terminated, truncated, info


def assert_absorbing(env: Any, terminated: bool, truncated: bool, info: dict[str, Any]) -> None:
    """Every further step pays nothing, keeps the flags and the step count, whatever the action."""
    names = env.unwrapped.action_names
    for skill in ("nav(sofa)", "STOP", "pick(apple)", "nav(sofa)"):
        _, reward, again_terminated, again_truncated, again = env.step(names.index(skill))
        assert reward == 0.0
        assert (again_terminated, again_truncated) == (terminated, truncated)
        assert again["steps"] == info["steps"] <= DOMAIN.budget and again["success"] == info["success"]


@pytest.mark.parametrize("through_make", [False, True])
def test_stepping_after_success_pays_nothing_and_stays_terminated(env_split: Path, env_episodes: list[Episode], through_make: bool) -> None:
    env = gym.make(ENV_IDS[0], data=env_split) if through_make else LanguageRearrangementEnv(env_split)
    env.reset(options={"episode_index": 0})
    terminated, truncated, info = play_plan(env, env_episodes[0], stop=False)
    assert terminated and not truncated and info["success"]
    assert_absorbing(env, terminated, truncated, info)


def test_stepping_after_stop_in_the_harder_variant_stays_terminated(env_split: Path, env_episodes: list[Episode]) -> None:
    env = gym.make(ENV_IDS[1], data=env_split)
    env.reset(options={"episode_index": 1})
    terminated, truncated, info = play_plan(env, env_episodes[1], stop=True)
    assert terminated and info["success"]
    assert_absorbing(env, terminated, truncated, info)


def test_steps_never_pass_32_after_truncation(env_split: Path) -> None:
    env = LanguageRearrangementEnv(env_split)
    env.reset(seed=3)
    nav = env.action_names.index("nav(sofa)")
    for _ in range(DOMAIN.budget):
        _, _, terminated, truncated, info = env.step(nav)
    assert truncated and not terminated and info["steps"] == DOMAIN.budget
    assert_absorbing(env, terminated, truncated, info)


def test_reset_after_the_end_starts_afresh(env_split: Path, env_episodes: list[Episode]) -> None:
    env = LanguageRearrangementEnv(env_split)
    env.reset(options={"episode_index": 0})
    play_plan(env, env_episodes[0], stop=False)
    env.reset(options={"episode_index": 0})
    _, reward, _, _, info = env.step(env.action_names.index(env_episodes[0].plan[0]))
    assert info["steps"] == 1 and reward != 0.0


@pytest.mark.parametrize("action", [-1, -62, 3.7, "5", True, np.bool_(True), 62, np.array([1]), None])
def test_actions_outside_the_space_are_refused(env_split: Path, action: Any) -> None:
    env = LanguageRearrangementEnv(env_split)
    env.reset(seed=0)
    with pytest.raises(LangbenchError, match=r"is not in the action space: an integer 0\.\.61"):
        env.step(action)


@pytest.mark.parametrize("action", [5, np.int64(5), np.int32(5), np.array(5)])
def test_integer_actions_of_every_usual_kind_are_taken(env_split: Path, action: Any) -> None:
    env = LanguageRearrangementEnv(env_split)
    env.reset(seed=0)
    assert env.step(action)[4]["steps"] == 1


def test_render_before_reset_is_a_clear_error(env_split: Path) -> None:
    for mode in ("ansi", "rgb_array"):
        with pytest.raises(LangbenchError, match="reset"):
            LanguageRearrangementEnv(env_split, render_mode=mode).render()


def test_step_after_close_is_a_clear_error(env_split: Path) -> None:
    env = LanguageRearrangementEnv(env_split)
    env.reset(seed=0)
    env.close()
    with pytest.raises(LangbenchError, match="after close"):
        env.step(0)
    with pytest.raises(LangbenchError, match="after close"):
        env.reset(seed=0)
