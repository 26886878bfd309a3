"""The policy reads what any agent reads: a privileged field added or an unread field removed changes nothing."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from langbench.env import LanguageRearrangementEnv
from langbench.learn.agent import learned_agent_factory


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
            changed += plain.loaded.policy.get_distribution(
                plain.loaded.policy.obs_to_tensor(plain.encoder.encode(observation))[0]).distribution.probs.argmax().item() != \
                plain.loaded.policy.get_distribution(plain.loaded.policy.obs_to_tensor(plain.encoder.encode(probe))[0]).distribution.probs.argmax().item()
            observation, *_ = env.step(env.action_names.index(skill))
    env.close()
    assert compared > 10 and changed > 0
