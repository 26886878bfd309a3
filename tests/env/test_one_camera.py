"""One camera: the environment's RGB observation, env.views() and `render --view ego` draw the same pictures of a state."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from langbench.env.env import IMAGE_SIZE, LanguageRearrangementEnv
from langbench.episodes import Episode
from langbench.scenes.render import ego_pixels, ego_views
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
            views, drawn = env.views(), ego_views(episode, catalogue, receptacle, size)
            assert np.array_equal(seen, views[0].rgb), receptacle  # the observation is the first view
            assert [v.label for v in views] == [d.label for d in drawn] and all(np.array_equal(v.rgb, d.rgb) for v, d in zip(views, drawn))
    env.close()


def test_the_views_of_a_step_and_the_ego_picture_of_them(env_split: Path, env_episodes: list[Episode]) -> None:
    catalogue = load_catalogue()
    env = LanguageRearrangementEnv(env_split, rgb_size=64)  # no rgb observation: views() still draws
    counts = []
    for index, episode in enumerate(env_episodes[:6]):
        for receptacle in sorted({o.receptacle for o in episode.objects if o.receptacle in {r.name for r in episode.receptacles if r.kind == "surface"}}):
            env.reset(options={"episode_index": index})  # a go-to episode may end on arriving: start afresh for each walk
            env.step(env.action_names.index(f"nav({receptacle})"))
            views = env.views()
            assert views is env.views()  # the same state: not drawn twice
            assert all(v.rgb.shape == (64, 64, 3) for v in views) and views[0].label == f"the whole {catalogue.receptacles[receptacle].noun}"
            counts.append(len(views))
            if len(views) > 1:
                row = ego_pixels(episode, catalogue, receptacle, 64)
                assert row.shape == (64, 64 * len(views) + 4 * (len(views) - 1), 3)  # side by side, 4 white columns apart
    env.close()
    assert max(counts) > 1, counts  # some surface needed a close-up


def test_the_picture_changes_with_where_the_robot_stands(env_episodes: list[Episode]) -> None:
    catalogue = load_catalogue()
    episode = env_episodes[0]
    start = ego_pixels(episode, catalogue, None, (64, 48))
    assert start.shape == (48, 64, 3)
    assert not np.array_equal(start, ego_pixels(episode, catalogue, episode.receptacles[0].name, (64, 48)))
