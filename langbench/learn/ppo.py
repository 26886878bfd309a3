"""Masked PPO of our own over the batched env (env/vector.py): arrays in, arrays out, one policy call a step.

sb3-contrib's MaskablePPO over the same env ran at 1,914 env steps/s: the env took 2-6% of its time,
the policy's forward and backward passes and sb3's per-minibatch Python about 80% (bench/vecenv.py,
README). This trainer steps `LanguageRearrangementVectorEnv` directly (same-step autoreset, so every
step is a real transition; the budget's end counts as the episode's end, as the task scores it a
failure), keeps each copy's instruction encoding from its episode's start, and trains the cheap
default policy (learn/ppo_policy.py) on large minibatches. Invalid skills are masked (`action_masks`:
only what the observation proves invalid), so results are those of masked PPO. Every hyperparameter is
a field of `PPOSettings`, written to config.json's `ppo` and read back when a run resumes. Training
runs in chunks of `chunk_rollouts` rollouts; after each, the checkpoint holds the policy, its
optimizer, the step count and `resume_state` (every copy's state and generator, the kept instruction
encodings, the sampling generator), so a run killed and rerun continues exactly as the uninterrupted
run (tests/learn/test_ppo.py). The policy may sit on a GPU; the env, the rollout's arrays and the
sampling generator stay on the CPU.
"""

from __future__ import annotations

import abc
import importlib.util
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
import torch
from gymnasium.vector import AutoresetMode
from torch.nn import functional as F

from langbench.env.vector import LanguageRearrangementVectorEnv
from langbench.env.wrappers import ObservationEncoder
from langbench.episodes import Episode
from langbench.errors import LangbenchError
from langbench.learn.ppo_policy import BagPolicy
from langbench.world import Catalogue

PPO_METRICS = ("timesteps", "episodes", "success_rate", "mean_reward", "policy_loss", "value_loss", "entropy", "steps_per_second", "seconds")
MAX_ENVS = 65_536


@dataclass(frozen=True)
class PPOSettings:
    """Every PPO hyperparameter (config.json's `ppo`); a rerun resumes only with the same ones."""

    envs: int = 256  # copies of the batched env
    rollout: int = 64  # steps per copy between updates
    batch_size: int = 2048
    epochs: int = 1  # passes over each rollout: the paper's one; two learned no better per step and ran 1.5x slower (README)
    learning_rate: float = 5e-4
    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    ent_coef: float = 0.01
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    chunk_rollouts: int = 16  # rollouts between checkpoints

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
    def per_rollout(self) -> int:
        return self.envs * self.rollout

    @property
    def chunk(self) -> int:
        return self.per_rollout * self.chunk_rollouts

    def to_json(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> "PPOSettings":
        unknown = sorted(set(data) - {field.name for field in fields(cls)})
        if unknown:
            raise LangbenchError(f"ppo.{unknown[0]} is not a PPO setting")
        return cls(**data)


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
        if importlib.util.find_spec("tensorboard") is None:  # torch.utils.tensorboard's SummaryWriter needs it
            raise LangbenchError("--tensorboard needs the tensorboard package (pip install tensorboard)")
        if tensorboard.exists() and not tensorboard.is_dir():
            raise LangbenchError("--tensorboard must be a directory", tensorboard)


def vector_env(episodes: Sequence[Episode], settings: PPOSettings, encoder: ObservationEncoder,
               catalogue: Catalogue) -> LanguageRearrangementVectorEnv:
    """`settings.envs` copies of the batched env with the policy's tokenizer and lengths, autoresetting in the same step."""
    return LanguageRearrangementVectorEnv(episodes, settings.envs, vocabulary=encoder.vocabulary, instruction_tokens=encoder.instruction_tokens,
                                          instruction_length=encoder.instruction_length, feedback_length=encoder.feedback_length,
                                          catalogue=catalogue, autoreset_mode=AutoresetMode.SAME_STEP, copy=False)


class RolloutTrainer(abc.ABC):
    """What PPO's trainers share: an iteration is a rollout and its update, and the resume state holds the env's, the generator's
    and the episodes' running returns. A trainer sets env, settings, generator, returns, timesteps and updates, and defines
    `_rollout() -> (rollout, successes, returns)`, `_update(rollout) -> mean losses` and its own part of the resume state."""

    env: LanguageRearrangementVectorEnv
    settings: PPOSettings
    generator: torch.Generator
    returns: np.ndarray
    timesteps: int
    updates: int

    @abc.abstractmethod
    def _rollout(self) -> tuple[Any, list[float], list[float]]:
        ...

    @abc.abstractmethod
    def _update(self, rollout: Any) -> dict[str, float]:
        ...

    @abc.abstractmethod
    def _own_state(self) -> dict[str, Any]:
        ...

    @abc.abstractmethod
    def _restore_own(self, saved: Mapping[str, Any]) -> None:
        ...

    def _step_env(self, actions: np.ndarray, successes: list[float], returns: list[float]) -> tuple[dict[str, np.ndarray], np.ndarray, np.ndarray]:
        """Step every copy, and add the success and return of each episode that ended; the observations, rewards and ends."""
        observations, reward, terminated, truncated, infos = self.env.step(actions)
        done = terminated | truncated
        self.returns += reward
        rows = np.flatnonzero(done)
        successes.extend(infos["success"][rows].astype(float).tolist())
        returns.extend(self.returns[rows].tolist())
        self.returns[rows] = 0.0
        return observations, reward, done

    def iterate(self) -> tuple[dict[str, float], list[float], list[float]]:
        """One rollout and its update: the update's mean losses, and the successes and returns of the episodes that ended."""
        rollout, successes, returns = self._rollout()
        losses = self._update(rollout)
        self.timesteps += self.settings.per_rollout
        return losses, successes, returns

    def resume_state(self) -> dict[str, Any]:
        """Everything besides the weights and the optimizer that the next rollout depends on, as tensors and numbers."""
        return {"env": as_tensors(self.env.get_state()), "generator": self.generator.get_state(), "returns": torch.from_numpy(self.returns.copy()),
                "updates": self.updates, **self._own_state()}

    def restore(self, saved: Mapping[str, Any], timesteps: int) -> None:
        """Continue where `resume_state` found the run, `timesteps` env steps in."""
        self.env.set_state(as_arrays(saved["env"]))
        self.generator.set_state(saved["generator"])
        self.returns[:] = saved["returns"].numpy()
        self.updates, self.timesteps = int(saved["updates"]), timesteps
        self._restore_own(saved)


def mean_terms(terms: Sequence[Mapping[str, float]]) -> dict[str, float]:
    """The mean of each loss term over an update's minibatches (there is at least one)."""
    return {key: sum(row[key] for row in terms) / len(terms) for key in terms[0]}


class Trainer(RolloutTrainer):
    """PPO's state across rollouts: the env, the policy and its Adam optimizer, the kept instruction encodings, the generator.

    Copy i of the env is seeded seed + i; actions and minibatch orders are drawn from one torch
    generator seeded `seed`; the policy's initial weights are the caller's.
    """

    def __init__(self, env: LanguageRearrangementVectorEnv, policy: BagPolicy, settings: PPOSettings, seed: int, device: str = "cpu") -> None:
        self.env, self.settings, self.device = env, settings, torch.device(device)
        self.policy = policy.to(self.device)
        self.optimizer = torch.optim.Adam(policy.parameters(), lr=settings.learning_rate, eps=1e-5)
        self.generator = torch.Generator().manual_seed(seed)
        self.timesteps, self.updates = 0, 0
        n, rollout = env.num_envs, settings.rollout
        self.returns = np.zeros(n)  # each copy's return so far in its episode
        observations, _ = env.reset(seed=seed)
        self.buffer = {key: np.zeros((rollout, *value.shape), value.dtype) for key, value in observations.items() if key != "instruction"}
        self.masks = np.zeros((rollout, n, len(env.actions)), bool)
        self.slots = np.zeros((rollout, n), np.int64)
        self.kept = self._encode(observations["instruction"])

    # -- acting ---------------------------------------------------------------------------------------------------------------

    def _encode(self, ids: np.ndarray) -> torch.Tensor:
        with torch.inference_mode():
            return self.policy.instruction(torch.from_numpy(ids).to(self.device))

    def _tensors(self, arrays: Mapping[str, np.ndarray]) -> dict[str, torch.Tensor]:
        return {key: torch.from_numpy(value).to(self.device) for key, value in arrays.items()}

    def _rollout(self) -> tuple[tuple[dict[str, torch.Tensor], np.ndarray], list[float], list[float]]:
        env, settings, n = self.env, self.settings, self.env.num_envs
        observations = env.observations()
        instructions, slot = [observations["instruction"].copy()], np.arange(n)
        shape = (settings.rollout, n)
        actions, rewards, dones = np.zeros(shape, np.int64), np.zeros(shape, np.float32), np.zeros(shape, bool)
        log_probs, values = torch.zeros(shape), torch.zeros(shape)
        successes: list[float] = []
        returns: list[float] = []
        for t in range(settings.rollout):
            for key, stored in self.buffer.items():
                stored[t] = observations[key]
            self.masks[t], self.slots[t] = env.action_masks(), slot
            with torch.inference_mode():  # cheaper than no_grad per op, and acting's tensors never reach a backward pass
                logits, value = self.policy(self.kept, self._tensors({key: stored[t] for key, stored in self.buffer.items()}),
                                            torch.from_numpy(self.masks[t]).to(self.device))
                action, log_probs[t] = sample(logits, self.generator)
            values[t] = value.cpu()
            actions[t] = action.numpy()
            observations, rewards[t], dones[t] = self._step_env(actions[t], successes, returns)
            if dones[t].any():
                rows = np.flatnonzero(dones[t])
                fresh = observations["instruction"][rows]
                slot = slot.copy()
                slot[rows] = sum(len(block) for block in instructions) + np.arange(len(rows))
                instructions.append(fresh)
                with torch.inference_mode():
                    self.kept[torch.from_numpy(rows).to(self.device)] = self._encode(fresh)
        with torch.inference_mode():
            last = self.policy(self.kept, self._tensors({key: observations[key] for key in self.buffer}),
                               torch.from_numpy(env.action_masks()).to(self.device))[1].cpu()
        advantages = gae(torch.from_numpy(rewards), values, torch.from_numpy(dones), last, settings.gamma, settings.gae_lambda)
        batch = {"actions": torch.from_numpy(actions), "log_probs": log_probs, "advantages": advantages, "returns": advantages + values}
        return (batch, np.concatenate(instructions)), successes, returns

    # -- learning -------------------------------------------------------------------------------------------------------------

    def _update(self, rollout: tuple[dict[str, torch.Tensor], np.ndarray]) -> dict[str, float]:
        """`epochs` passes over the rollout's steps in shuffled minibatches; `rollout` is the batch and every instruction played."""
        (batch, instructions), settings, device = rollout, self.settings, self.device
        total = settings.per_rollout
        flat = {key: torch.from_numpy(value.reshape(total, *value.shape[2:])).to(device) for key, value in self.buffer.items()}
        masks, slots = torch.from_numpy(self.masks.reshape(total, -1)).to(device), torch.from_numpy(self.slots.reshape(total)).to(device)
        taken = {key: value.reshape(total).to(device) for key, value in batch.items()}
        ids = torch.from_numpy(instructions).to(device)
        terms = []
        for _ in range(settings.epochs):
            order = torch.randperm(total, generator=self.generator).to(device)
            for start in range(0, total, settings.batch_size):
                rows = order[start: start + settings.batch_size]
                logits, values = self.policy(self.policy.instruction(ids)[slots[rows]], {key: value[rows] for key, value in flat.items()},
                                             masks[rows])
                terms.append(descend(self.policy, self.optimizer, settings, logits, values, {key: value[rows] for key, value in taken.items()}))
        self.updates += 1
        return mean_terms(terms)

    def _own_state(self) -> dict[str, Any]:
        return {"kept": self.kept.cpu().clone()}

    def _restore_own(self, saved: Mapping[str, Any]) -> None:
        self.kept = saved["kept"].to(self.device).clone()


def sample(logits: torch.Tensor, generator: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:
    """[N] skills drawn from the masked softmax of [N, A] logits with `generator` (on the CPU), and their log-probabilities."""
    logp = torch.log_softmax(logits, dim=1).cpu()
    noise = torch.rand(logp.shape, generator=generator)  # Gumbel-max: a draw from softmax(logp), cheaper than multinomial
    action = (logp - torch.log(-torch.log(noise))).argmax(1, keepdim=True)
    return action[:, 0], logp.gather(1, action)[:, 0]


def descend(policy: torch.nn.Module, optimizer: torch.optim.Optimizer, settings: PPOSettings, logits: torch.Tensor, values: torch.Tensor,
            taken: Mapping[str, torch.Tensor]) -> dict[str, float]:
    """One gradient step on a minibatch's clipped PPO loss (`taken`: the rollout's actions, log-probabilities, advantages and
    returns of the rows `logits` [R, A] and `values` [R] recompute); the loss terms."""
    logp = torch.log_softmax(logits, dim=1)
    advantages = taken["advantages"]
    if len(advantages) > 1:
        advantages = (advantages - advantages.mean()) / (advantages.std() + 1e-8)
    ratio = torch.exp(logp.gather(1, taken["actions"][:, None])[:, 0] - taken["log_probs"])
    clip = settings.clip_range
    policy_loss = -torch.min(ratio * advantages, ratio.clamp(1 - clip, 1 + clip) * advantages).mean()
    value_loss = F.mse_loss(values, taken["returns"])
    entropy = -(logp.exp() * logp).sum(1).mean()  # masked skills: probability 0 and a finite log, so they add 0
    loss = policy_loss + settings.vf_coef * value_loss - settings.ent_coef * entropy
    optimizer.zero_grad(set_to_none=True)
    loss.backward()
    torch.nn.utils.clip_grad_norm_(policy.parameters(), settings.max_grad_norm)
    optimizer.step()
    return {"policy_loss": float(policy_loss.detach()), "value_loss": float(value_loss.detach()), "entropy": float(entropy.detach())}


def gae(rewards: torch.Tensor, values: torch.Tensor, dones: torch.Tensor, last: torch.Tensor, gamma: float, lam: float) -> torch.Tensor:
    """Generalised advantage estimates of a [T, N] rollout; an episode's end (`dones`) cuts the bootstrap."""
    advantages = torch.zeros_like(values)
    running, following = torch.zeros_like(last), last
    for t in reversed(range(len(rewards))):
        alive = (~dones[t]).float()
        delta = rewards[t] + gamma * following * alive - values[t]
        running = delta + gamma * lam * alive * running
        advantages[t] = running
        following = values[t]
    return advantages


def train_chunk(trainer: RolloutTrainer, timesteps: int, on_steps: Callable[[int], None] | None = None,
                writer: Any = None) -> dict[str, float]:
    """Rollouts and updates for about `timesteps` more env steps (whole rollouts); the chunk's metrics row."""
    started, before = time.perf_counter(), trainer.timesteps
    losses: list[dict[str, float]] = []
    successes: list[float] = []
    returns: list[float] = []
    for _ in range(max(1, math.ceil(timesteps / trainer.settings.per_rollout))):
        update, ended, paid = trainer.iterate()
        losses.append(update)
        successes += ended
        returns += paid
        if on_steps:
            on_steps(trainer.settings.per_rollout)
        if writer is not None:
            for key, value in update.items():
                writer.add_scalar(f"train/{key}", value, trainer.timesteps)
            if ended:
                writer.add_scalar("rollout/success_rate", float(np.mean(ended)), trainer.timesteps)
                writer.add_scalar("rollout/mean_reward", float(np.mean(paid)), trainer.timesteps)
    seconds = time.perf_counter() - started
    return {"timesteps": trainer.timesteps, "episodes": len(successes), "success_rate": float(np.mean(successes)) if successes else 0.0,
            "mean_reward": float(np.mean(returns)) if returns else 0.0,
            **{key: float(np.mean([row[key] for row in losses])) for key in losses[0]},
            "steps_per_second": (trainer.timesteps - before) / seconds if seconds else 0.0, "seconds": seconds}


def as_tensors(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return torch.from_numpy(value.copy())
    if isinstance(value, Mapping):
        return {key: as_tensors(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [as_tensors(item) for item in value]
    return value


def as_arrays(value: Any) -> Any:
    if isinstance(value, torch.Tensor):
        return value.numpy().copy()
    if isinstance(value, Mapping):
        return {key: as_arrays(item) for key, item in value.items()}
    if isinstance(value, list):
        return [as_arrays(item) for item in value]
    return value
