"""One camera: the environment's RGB observation and `render --view ego` draw the same picture of a state."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from langbench.env.env import IMAGE_SIZE, LanguageRearrangementEnv
from langbench.episodes import Episode
from langbench.scenes.render import ego_pixels
from langbench.world import load_catalogue


def test_the_env_observation_is_the_rendered_ego_view(env_split: Path, env_episodes: list[Episode]) -> None:
    catalogue = load_catalogue()
    env = LanguageRearrangementEnv(env_split, rgb=True)
    size = (IMAGE_SIZE, IMAGE_SIZE)
    for index in (0, 1):
        episode = env_episodes[index]
        first, _ = env.reset(options={"episode_index": index})
        assert np.array_equal(first["rgb"], ego_pixels(episode, catalogue, None, size))
        # the robot's own container shows its door as the episode left it, the others are shut: one rule for both
        for receptacle in (episode.receptacles[0].name, "fridge"):
            if receptacle not in {r.name for r in episode.receptacles}:
                continue
            seen = env.step(env.action_names.index(f"nav({receptacle})"))[0]["rgb"]
            assert np.array_equal(seen, ego_pixels(episode, catalogue, receptacle, size)), receptacle
    env.close()


def test_the_picture_changes_with_where_the_robot_stands(env_episodes: list[Episode]) -> None:
    catalogue = load_catalogue()
    episode = env_episodes[0]
    start = ego_pixels(episode, catalogue, None, (64, 48))
    assert start.shape == (48, 64, 3)
    assert not np.array_equal(start, ego_pixels(episode, catalogue, episode.receptacles[0].name, (64, 48)))
