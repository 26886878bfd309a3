"""PPO on the environment's reward: sb3-contrib's MaskablePPO stepping the batched env (env/vector.py) through learn/vecenv.py.

Invalid skills are masked (`action_masks`: only what the observation proves invalid), so results
from this trainer are those of masked PPO. Episodes are drawn from the run's first `episodes`
train episodes. Every hyperparameter is a field of `PPOSettings`, written to config.json's `ppo`
and read back from there when a run resumes. Training proceeds in chunks of `chunk_rollouts`
rollouts; after each, the checkpoint holds the policy, its optimizer and the step count, and
`resume_state` everything else the next chunk depends on (every copy's state and generator, the
last observations' episode starts, torch's, numpy's and Python's random states), so a run killed
and rerun continues exactly as the uninterrupted run (tests/learn/test_ppo.py).
"""

from __future__ import annotations

import importlib.util
import math
import random
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
import torch
from gymnasium.vector import AutoresetMode
from sb3_contrib import MaskablePPO
from stable_baselines3.common.callbacks import BaseCallback

from langbench.env.vector import LanguageRearrangementVectorEnv
from langbench.episodes import Episode
from langbench.errors import LangbenchError
from langbench.learn.agent import observation_encoder
from langbench.learn.policy import PolicySpec, policy_kwargs
from langbench.learn.vecenv import SB3VectorEnv
from langbench.world import Catalogue

PPO_METRICS = ("timesteps", "episodes", "success_rate", "mean_reward", "steps_per_second", "seconds")
MAX_ENVS = 65_536


@dataclass(frozen=True)
class PPOSettings:
    """Every PPO hyperparameter (config.json's `ppo`); a rerun resumes only with the same ones."""

    envs: int = 64  # copies of the batched env
    rollout: int = 128  # steps per copy between updates
    batch_size: int = 1024
    epochs: int = 4  # passes over each rollout
    learning_rate: float = 3e-4
    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    ent_coef: float = 0.01
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    chunk_rollouts: int = 4  # rollouts between checkpoints

    def __post_init__(self) -> None:
        for field in fields(self):
            value = getattr(self, field.name)
            if field.type == "int":
                if not isinstance(value, int) or isinstance(value, bool) or not 1 <= value <= (MAX_ENVS if field.name == "envs" else 1 << 20):
                    raise LangbenchError(f"ppo.{field.name} must be a whole number from 1 to {MAX_ENVS if field.name == 'envs' else 1 << 20}, not {value!r}")
            elif isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0 \
                    or (field.name in ("gamma", "gae_lambda") and value > 1) or (field.name == "learning_rate" and not 0 < value < 1):
                raise LangbenchError(f"ppo.{field.name} must be a finite number in its range (gamma and gae_lambda in [0, 1]), not {value!r}")

    @property
    def chunk(self) -> int:
        return self.envs * self.rollout * self.chunk_rollouts

    def to_json(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> "PPOSettings":
        unknown = sorted(set(data) - {field.name for field in fields(cls)})
        if unknown:
            raise LangbenchError(f"ppo.{unknown[0]} is not a PPO setting")
        return cls(**data)


class _Outcomes(BaseCallback):
    """Counts finished episodes, successes and returns from the adapter's episode infos."""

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


def device_for(asked: str) -> str:
    """`auto`: the GPU when torch sees one; `cuda` without one is refused."""
    available = torch.cuda.is_available()
    if asked == "cuda" and not available:
        raise LangbenchError("--device cuda: torch sees no GPU here (use --device cpu or auto)")
    if asked not in ("auto", "cpu", "cuda"):
        raise LangbenchError(f"--device must be auto, cpu or cuda, not {asked!r}")
    return "cuda" if asked == "cuda" or (asked == "auto" and available) else "cpu"


def check_outputs(device: str, tensorboard: Path | None) -> None:
    """Refuse, before a run directory exists, a device torch does not see and TensorBoard logs without the tensorboard package."""
    device_for(device)
    if tensorboard is not None:
        if importlib.util.find_spec("tensorboard") is None:  # stable-baselines3's writer needs it
            raise LangbenchError("--tensorboard needs the tensorboard package (pip install tensorboard)")
        if tensorboard.exists() and not tensorboard.is_dir():
            raise LangbenchError("--tensorboard must be a directory", tensorboard)


def make_model(spec: PolicySpec, settings: PPOSettings, vocabulary: Any, episodes: Sequence[Episode], catalogue: Catalogue, seed: int,
               device: str = "cpu", tensorboard: Path | None = None) -> MaskablePPO:
    """MaskablePPO with the run's policy architecture over `settings.envs` copies of the batched env (copy i seeded seed + i)."""
    encoder = observation_encoder(spec, vocabulary, catalogue)
    env = LanguageRearrangementVectorEnv(episodes, settings.envs, vocabulary=vocabulary, instruction_tokens=encoder.instruction_tokens,
                                         instruction_length=spec.instruction_length, feedback_length=spec.feedback_length,
                                         catalogue=catalogue, autoreset_mode=AutoresetMode.SAME_STEP)
    return MaskablePPO("MultiInputPolicy", SB3VectorEnv(env), n_steps=settings.rollout, batch_size=settings.batch_size,
                       n_epochs=settings.epochs, learning_rate=settings.learning_rate, gamma=settings.gamma, gae_lambda=settings.gae_lambda,
                       clip_range=settings.clip_range, ent_coef=settings.ent_coef, vf_coef=settings.vf_coef,
                       max_grad_norm=settings.max_grad_norm, seed=seed, policy_kwargs=policy_kwargs(spec), verbose=0, device=device,
                       tensorboard_log=str(tensorboard) if tensorboard else None)


def train_chunk(model: MaskablePPO, timesteps: int, on_steps: Callable[[int], None] | None = None) -> dict[str, float]:
    """Run PPO for about `timesteps` more env steps; the chunk's metrics."""
    outcomes = _Outcomes()
    before, started = model.num_timesteps, time.perf_counter()
    model.learn(timesteps, reset_num_timesteps=False, callback=outcomes, progress_bar=False, tb_log_name="ppo")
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


def resume_state(model: MaskablePPO) -> dict[str, Any]:
    """Everything besides the weights that the next chunk depends on, as tensors, numbers and strings (no pickled objects)."""
    numpy_state = np.random.get_state(legacy=False)
    return {"env": _tensors(model.get_env().get_state()), "episode_starts": torch.from_numpy(np.asarray(model._last_episode_starts).copy()),
            "updates": int(model._n_updates), "episode_number": int(model._episode_num), "torch": torch.get_rng_state(),
            "cuda": torch.cuda.get_rng_state_all() if torch.cuda.is_available() else [],
            "numpy": {**numpy_state, "state": {"key": torch.from_numpy(numpy_state["state"]["key"].astype(np.int64)),
                                               "pos": int(numpy_state["state"]["pos"])}},
            "python": [random.getstate()[0], list(random.getstate()[1]), random.getstate()[2]]}


def restore(model: MaskablePPO, saved: Mapping[str, Any], timesteps: int) -> None:
    """Put a model built afresh where `resume_state` found the run, `timesteps` env steps in."""
    env = model.get_env()
    env.set_state(_arrays(saved["env"]))
    model.num_timesteps = timesteps
    model._last_obs = env.observations()
    model._last_episode_starts = saved["episode_starts"].numpy().copy()
    model._n_updates, model._episode_num = int(saved["updates"]), int(saved["episode_number"])
    torch.set_rng_state(saved["torch"])
    if saved["cuda"] and torch.cuda.is_available():
        torch.cuda.set_rng_state_all(saved["cuda"])
    numpy_state = dict(saved["numpy"])
    numpy_state["state"] = {"key": saved["numpy"]["state"]["key"].numpy().astype(np.uint32), "pos": saved["numpy"]["state"]["pos"]}
    np.random.set_state(numpy_state)
    version, values, gauss = saved["python"]
    random.setstate((version, tuple(values), gauss))


def _tensors(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return torch.from_numpy(value.copy())
    if isinstance(value, Mapping):
        return {key: _tensors(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [_tensors(item) for item in value]
    return value


def _arrays(value: Any) -> Any:
    if isinstance(value, torch.Tensor):
        return value.numpy().copy()
    if isinstance(value, Mapping):
        return {key: _arrays(item) for key, item in value.items()}
    if isinstance(value, list):
        return [_arrays(item) for item in value]
    return value
