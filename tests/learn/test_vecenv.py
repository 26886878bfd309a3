"""The stable-baselines3 adapter: SB3's infos for the copies that end, its masks, and MaskablePPO on it unchanged."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from sb3_contrib import MaskablePPO
from sb3_contrib.common.maskable.utils import get_action_masks, is_masking_supported

from langbench.env.vector import LanguageRearrangementVectorEnv
from langbench.errors import LangbenchError
from langbench.learn.vecenv import SB3VectorEnv


def _adapter(root: Path, copies: int = 3) -> SB3VectorEnv:
    return SB3VectorEnv(LanguageRearrangementVectorEnv(root / "train", copies, autoreset_mode=AutoresetMode.SAME_STEP))


def test_the_budgets_end_gives_sb3s_terminal_infos(learn_root: Path) -> None:
    venv = _adapter(learn_root)
    venv.seed(5)
    first = venv.reset()
    nav = 0  # nav(first receptacle): never ends an episode by itself
    returns = np.zeros(3)
    for step in range(1, 33):
        observations, rewards, dones, infos = venv.step(np.full(3, nav))
        returns += rewards
        if step < 32:
            assert not dones.any() and infos == [{}, {}, {}]
    assert dones.all()
    for info, paid in zip(infos, returns):
        assert info["TimeLimit.truncated"] and info["episode"]["l"] == 32 and not info["success"]
        assert info["episode"]["r"] == pytest.approx(paid, abs=1e-4)
        assert set(info["terminal_observation"]) == set(observations)
        assert info["terminal_observation"]["location"] != 0  # the end's observation, not the next episode's start
    assert (observations["location"] == 0).all() and (observations["last_action"] == 62).all()  # the next episodes have begun
    assert first["instruction"].shape == (3, 64)


def test_maskable_ppo_reads_the_masks_and_learns_on_it_unchanged(learn_root: Path) -> None:
    venv = _adapter(learn_root, 4)
    assert is_masking_supported(venv)
    venv.reset()
    assert np.array_equal(get_action_masks(venv), venv.env.action_masks())
    model = MaskablePPO("MultiInputPolicy", venv, n_steps=32, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.learn(256)
    assert model.num_timesteps == 256


def test_a_next_step_env_is_refused(learn_root: Path) -> None:
    with pytest.raises(LangbenchError, match="SAME_STEP"):
        SB3VectorEnv(LanguageRearrangementVectorEnv(learn_root / "train", 2))
