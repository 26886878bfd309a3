"""PPO on the environment's reward: sb3-contrib's MaskablePPO over vectorised TokenObservation environments.

Invalid skills are masked (`TokenObservation.action_masks`: only what the observation proves invalid),
so results from this trainer are those of masked PPO. Episodes are drawn from the run's first
`episodes` train episodes. Training proceeds in chunks of CHUNK_ROLLOUTS rollouts; after each the
policy, its optimizer and the step count are checkpointed, so a rerun resumes where it stopped.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from sb3_contrib import MaskablePPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv

from langbench.env.env import LanguageRearrangementEnv
from langbench.env.wrappers import TokenObservation
from langbench.episodes import Episode
from langbench.learn.agent import observation_encoder
from langbench.learn.policy import PolicySpec, policy_kwargs
from langbench.world import Catalogue

ENVS = 8
ROLLOUT = 128  # steps per env between updates
CHUNK_ROLLOUTS = 4
PPO_METRICS = ("timesteps", "episodes", "success_rate", "mean_reward", "steps_per_second", "seconds")


class _Outcomes(BaseCallback):
    """Counts finished episodes, successes and returns from the Monitor's episode records."""

    def __init__(self) -> None:
        super().__init__()
        self.successes: list[float] = []
        self.returns: list[float] = []

    def _on_step(self) -> bool:
        for info in self.locals.get("infos", ()):
            if "episode" in info:
                self.successes.append(float(info.get("success", False)))
                self.returns.append(float(info["episode"]["r"]))
        return True


def make_model(spec: PolicySpec, vocabulary: Any, episodes: Sequence[Episode], catalogue: Catalogue, seed: int) -> MaskablePPO:
    """MaskablePPO with the run's policy architecture over ENVS copies of the env (each its own seed)."""
    def make(rank: int) -> Callable[[], gym.Env[Any, Any]]:
        def build() -> gym.Env[Any, Any]:
            encoder = observation_encoder(spec, vocabulary, catalogue)
            env = TokenObservation(LanguageRearrangementEnv(episodes, catalogue=catalogue), vocabulary, encoder.instruction_tokens,
                                   spec.instruction_length, spec.feedback_length)
            env.reset(seed=seed * 1000 + rank)
            return Monitor(env)
        return build

    venv = DummyVecEnv([make(rank) for rank in range(ENVS)])
    return MaskablePPO("MultiInputPolicy", venv, n_steps=ROLLOUT, batch_size=256, n_epochs=4, learning_rate=3e-4, gamma=0.99,
                       ent_coef=0.01, seed=seed, policy_kwargs=policy_kwargs(spec), verbose=0, device="cpu")


def train_chunk(model: MaskablePPO, timesteps: int, on_steps: Callable[[int], None] | None = None) -> dict[str, float]:
    """Run PPO for about `timesteps` more env steps; the chunk's metrics."""
    outcomes = _Outcomes()
    before, started = model.num_timesteps, time.perf_counter()
    model.learn(timesteps, reset_num_timesteps=False, callback=outcomes, progress_bar=False)
    seconds = time.perf_counter() - started
    done = model.num_timesteps - before
    if on_steps:
        on_steps(done)
    return {"timesteps": model.num_timesteps, "episodes": len(outcomes.successes),
            "success_rate": float(np.mean(outcomes.successes)) if outcomes.successes else 0.0,
            "mean_reward": float(np.mean(outcomes.returns)) if outcomes.returns else 0.0,
            "steps_per_second": done / seconds if seconds else 0.0, "seconds": seconds}


def load_into(model: MaskablePPO, state: Mapping[str, Any]) -> None:
    """A checkpoint's policy (and optimizer, when it has one of the same shape) into the model."""
    model.policy.load_state_dict(state["policy"])
    if state.get("optimizer") is not None and state.get("algo") == "ppo":
        model.policy.optimizer.load_state_dict(state["optimizer"])
