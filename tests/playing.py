"""Play one episode of an environment with an agent, to its end: the tests' one loop over reset, act and step."""

from __future__ import annotations

from typing import Any

from langbench.env import LanguageRearrangementEnv


def play(env: LanguageRearrangementEnv, agent: Any, index: int) -> tuple[bool, list[dict[str, Any]]]:
    """Whether episode `index` ended in success, and every step's info."""
    observation, info = env.reset(options={"episode_index": index})
    agent.reset(observation, info)
    infos = []
    while True:
        observation, _, terminated, truncated, step_info = env.step(agent.act(observation))
        infos.append(step_info)
        if terminated or truncated:
            return step_info["success"], infos
