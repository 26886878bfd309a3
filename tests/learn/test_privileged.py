"""The policy reads what any agent reads: a privileged field added or an unread field removed changes nothing."""

from __future__ import annotations

from pathlib import Path

from typing import Any

import numpy as np
import torch

from langbench.env import LanguageRearrangementEnv
from langbench.learn.agent import LearnedAgent, learned_agent_factory


def first_step_logits(agent: LearnedAgent, observation: dict[str, Any]) -> torch.Tensor:
    arrays = {key: torch.as_tensor(np.asarray(value))[None] for key, value in agent.encoder.encode(observation).items()}
    policy = agent.loaded.policy
    with torch.no_grad():
        return policy.step(arrays, policy.initial_state(1), torch.tensor([True]), torch.ones(1, 62, dtype=torch.bool))[0]


def test_a_privileged_field_added_and_an_unread_one_removed_give_the_same_action(learn_root: Path, bc_run: Path) -> None:
    env = LanguageRearrangementEnv(learn_root / "train", privileged=True, rgb=True, rgb_size=128)
    plain, tampered = (learned_agent_factory(bc_run)(env.action_names, np.random.default_rng(0)) for _ in range(2))
    compared = changed = 0
    for episode in range(6):
        observation, info = env.reset(options={"episode_index": episode})
        for agent in (plain, tampered):
            agent.reset(observation, info)
        for skill in info["plan"]:
            assert "rgb" in observation
            altered = {key: value for key, value in observation.items() if key != "rgb"}  # the camera, which it never reads
            altered["plan"] = info["plan"]  # the solution, which it must never read
            assert plain.act(observation) == tampered.act(altered)
            compared += 1
            probe = dict(altered, holding=(observation["holding"] + 1) % 34)  # a field it does read
            changed += not torch.allclose(first_step_logits(plain, observation), first_step_logits(plain, probe))
            observation, *_ = env.step(env.action_names.index(skill))
    env.close()
    assert compared > 10 and changed > 0
