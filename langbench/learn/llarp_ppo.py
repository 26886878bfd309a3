"""Masked PPO for the LLaRP policy over the batched environment: cached rollouts, whole-episode updates.

A rollout steps `envs` copies of LanguageRearrangementVectorEnv (same-step autoreset) for ROLLOUT steps,
one cached LM position per copy and step. Each copy's current episode is kept from its first step, so
the update can recompute every episode touched by the rollout from its start with the episode-local
mask (`LlarpPolicy.sequence`); positions from before the rollout are context only. The budget's end
(32 steps) is treated as the episode's end, as the task counts it a failure. Hyperparameters are the
paper's for LLaRP (AdamW 3e-4, 32 rollout steps, one PPO epoch, entropy 0.01, value 0.5), with four
minibatches of whole episodes instead of six, for the smaller batches here. The policy may sit on a GPU;
the env, the rollout's arrays and the sampling generator stay on the CPU. `cache=False` acts without
the cache (the whole episode again each step): the baseline bench/llarp.py measures against.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch

from langbench.env.vector import LanguageRearrangementVectorEnv
from langbench.env.wrappers import Tokenizer, Vocabulary
from langbench.learn.llarp import HORIZON, LlarpPolicy, LlarpSpec
from langbench.learn.ppo import gae
from langbench.world import Catalogue

ROLLOUT = 32
EPOCHS, MINIBATCHES = 1, 4
GROUPS = 4  # LM calls per minibatch, by length (bench/llarp.py)
GAMMA, LAMBDA, CLIP, ENTROPY, VALUE = 0.99, 0.95, 0.2, 0.01, 0.5
MAX_GRAD_NORM = 0.5
METRICS = ("timesteps", "episodes", "success_rate", "mean_reward", "policy_loss", "value_loss", "entropy", "steps_per_second", "seconds")


@dataclass
class Episodes:
    """Each copy's current episode from its first step: instruction ids and the observations so far."""

    instruction: np.ndarray
    history: dict[str, np.ndarray]
    length: np.ndarray
    returns: np.ndarray

    @classmethod
    def empty(cls, observations: dict[str, np.ndarray]) -> "Episodes":
        n = len(observations["feedback"])
        history = {key: np.zeros((n, HORIZON, *value.shape[1:]), value.dtype) for key, value in observations.items() if key != "instruction"}
        return cls(observations["instruction"].copy(), history, np.zeros(n, np.int64), np.zeros(n))


@dataclass
class Segment:
    """One episode's observations up to the rollout's last step in it; `first` is the first position the rollout took."""

    env: int
    instruction: np.ndarray
    history: dict[str, np.ndarray]
    first: int
    first_time: int


@dataclass
class Trainer:
    """PPO state across rollouts: the env, the policy and its optimizer, the cache and the episodes in flight."""

    env: LanguageRearrangementVectorEnv
    policy: LlarpPolicy
    optimizer: torch.optim.Optimizer
    seed: int
    cache: bool = True
    timesteps: int = 0
    updates: int = 0
    observations: dict[str, np.ndarray] = field(init=False)
    starts: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        self.observations, _ = self.env.reset(seed=self.seed)
        n = self.env.num_envs
        self.starts = np.ones(n, bool)
        self.state = self.policy.initial_state(n)
        self.episodes = Episodes.empty(self.observations)
        self.generator = torch.Generator().manual_seed(self.seed)

    def iterate(self) -> dict[str, float]:
        """One rollout and its update; the metrics row."""
        started = time.perf_counter()
        batch, segments, outcomes = self._rollout()
        losses = self._update(batch, segments)
        seconds = time.perf_counter() - started
        steps = ROLLOUT * self.env.num_envs
        self.timesteps += steps
        self.updates += 1
        successes, returns = outcomes
        return {"timesteps": self.timesteps, "episodes": len(successes), "success_rate": float(np.mean(successes)) if successes else 0.0,
                "mean_reward": float(np.mean(returns)) if returns else 0.0, **losses, "steps_per_second": steps / seconds, "seconds": seconds}

    def rollout_only(self) -> int:
        """One rollout without the update (the bench's acting rate); the env steps taken."""
        self._rollout()
        return ROLLOUT * self.env.num_envs

    # -- acting ---------------------------------------------------------------------------------------------------------------

    def _act(self, observations: dict[str, np.ndarray], starts: np.ndarray, masks: np.ndarray,
             state: dict[str, torch.Tensor]) -> tuple[torch.Tensor, torch.Tensor]:
        tensors = {key: torch.as_tensor(value) for key, value in observations.items()}
        if self.cache:
            logits, values, _ = self.policy.step(tensors, state, torch.as_tensor(starts), torch.as_tensor(masks))
            return logits.cpu(), values.cpu()
        episodes = self.episodes  # the whole episode again: every position recomputed
        lengths = torch.as_tensor(episodes.length)
        history = {key: torch.as_tensor(value[:, : int(lengths.max())]) for key, value in episodes.history.items()}
        with torch.no_grad():
            logits, values = self.policy.sequence(torch.as_tensor(episodes.instruction), history, lengths, torch.as_tensor(masks),
                                                  at=(torch.arange(len(lengths)), lengths - 1))
        return logits.cpu(), values.cpu()

    def _record(self, observations: dict[str, np.ndarray], starts: np.ndarray) -> None:
        """Append this step's observation to each copy's episode (a copy that starts one forgets the last)."""
        episodes = self.episodes
        rows = np.flatnonzero(starts)
        episodes.length[rows] = 0
        episodes.returns[rows] = 0.0
        episodes.instruction[rows] = observations["instruction"][rows]
        every = np.arange(len(episodes.length))
        for key, history in episodes.history.items():
            history[every, episodes.length] = observations[key]
        episodes.length += 1

    def _rollout(self) -> tuple[dict[str, torch.Tensor], list[Segment], tuple[list[float], list[float]]]:
        n, env = self.env.num_envs, self.env
        masks = np.zeros((ROLLOUT, n, len(env.actions)), bool)
        actions, rewards, dones = np.zeros((ROLLOUT, n), np.int64), np.zeros((ROLLOUT, n), np.float32), np.zeros((ROLLOUT, n), bool)
        log_probs, values = torch.zeros(ROLLOUT, n), torch.zeros(ROLLOUT, n)
        segments: list[Segment] = []
        first = self.episodes.length.copy()  # the positions the rollout starts at (reset rows start at 0 below)
        first[self.starts] = 0
        first_time = np.zeros(n, np.int64)
        successes: list[float] = []
        returns: list[float] = []
        for t in range(ROLLOUT):
            masks[t] = env.action_masks()
            self._record(self.observations, self.starts)
            logits, value = self._act(self.observations, self.starts, masks[t], self.state)
            distribution = torch.distributions.Categorical(logits=logits)
            action = torch.multinomial(distribution.probs, 1, generator=self.generator)[:, 0]
            log_probs[t], values[t], actions[t] = distribution.log_prob(action), value, action.numpy()
            self.observations, reward, terminated, truncated, infos = env.step(actions[t])
            rewards[t], dones[t] = reward, terminated | truncated
            self.episodes.returns += reward
            for i in np.flatnonzero(dones[t]):
                segments.append(self._segment(int(i), int(first[i]), int(first_time[i])))
                successes.append(float(infos["success"][i]))
                returns.append(float(self.episodes.returns[i]))
                first[i], first_time[i] = 0, t + 1
            self.starts = dones[t].copy()
        for i in range(n):
            if first_time[i] < ROLLOUT:
                segments.append(self._segment(i, int(first[i]), int(first_time[i])))
        with torch.no_grad():  # the value of the next observation, from a copy of the cache
            probe = {key: value.clone() for key, value in self.state.items()}
            last = self._bootstrap(probe)
        advantages = gae(torch.as_tensor(rewards), values, torch.as_tensor(dones), last, GAMMA, LAMBDA)
        batch = {"actions": torch.as_tensor(actions), "log_probs": log_probs, "advantages": advantages, "returns": advantages + values,
                 "masks": torch.as_tensor(masks)}
        return batch, segments, (successes, returns)

    def _bootstrap(self, state: dict[str, torch.Tensor]) -> torch.Tensor:
        if not self.cache:
            saved = (self.episodes.length.copy(), {k: v.copy() for k, v in self.episodes.history.items()}, self.episodes.instruction.copy())
            self._record(self.observations, self.starts)
            _, value = self._act(self.observations, self.starts, self.env.action_masks(), state)
            self.episodes.length, self.episodes.history, self.episodes.instruction = saved[0], saved[1], saved[2]
            return value
        _, value = self._act(self.observations, self.starts, self.env.action_masks(), state)
        return value

    def _segment(self, i: int, first: int, first_time: int) -> Segment:
        length = int(self.episodes.length[i])
        return Segment(i, self.episodes.instruction[i].copy(), {key: value[i, :length].copy() for key, value in self.episodes.history.items()},
                       first, first_time)

    # -- learning -------------------------------------------------------------------------------------------------------------

    def _update(self, batch: dict[str, torch.Tensor], segments: list[Segment]) -> dict[str, float]:
        self.policy.train()
        sums = {"policy_loss": 0.0, "value_loss": 0.0, "entropy": 0.0}
        count = 0
        for _ in range(EPOCHS):
            order = torch.randperm(len(segments), generator=self.generator).tolist()
            for chunk in np.array_split(np.array(order), MINIBATCHES):
                if not len(chunk):
                    continue
                losses = self._minibatch(batch, [segments[j] for j in chunk])
                for key in sums:
                    sums[key] += losses[key]
                count += 1
        self.policy.train(False)
        return {key: value / max(count, 1) for key, value in sums.items()}

    def _minibatch(self, batch: dict[str, torch.Tensor], segments: list[Segment]) -> dict[str, float]:
        logits, values, times, envs = [], [], [], []
        for group in _by_length(segments, self.policy.pad_id):  # one LM call per group of like lengths: the same loss, less padding
            longest = max(len(s.history["feedback"]) for s in group)
            lengths = torch.tensor([len(s.history["feedback"]) for s in group])
            observations = {key: torch.as_tensor(np.stack([_pad(s.history[key], longest) for s in group])) for key in group[0].history}
            rows, positions, group_times, group_envs = [], [], [], []
            for row, s in enumerate(group):
                taken = np.arange(s.first, len(s.history["feedback"]))
                rows.extend([row] * len(taken))
                positions.extend(taken.tolist())
                group_times.extend((s.first_time + taken - s.first).tolist())
                group_envs.extend([s.env] * len(taken))
            at = (torch.tensor(rows, dtype=torch.long), torch.tensor(positions, dtype=torch.long))
            instruction = torch.as_tensor(np.stack([s.instruction for s in group]))
            group_logits, group_values = self.policy.sequence(instruction, observations, lengths, batch["masks"][group_times, group_envs], at)
            logits.append(group_logits)
            values.append(group_values)
            times.extend(group_times)
            envs.extend(group_envs)
        times_t, envs_t = torch.tensor(times, dtype=torch.long), torch.tensor(envs, dtype=torch.long)
        logits, values = torch.cat(logits), torch.cat(values)
        device = logits.device
        distribution = torch.distributions.Categorical(logits=logits)
        taken = {key: batch[key][times_t, envs_t].to(device) for key in ("actions", "advantages", "log_probs", "returns")}
        actions, advantages = taken["actions"], taken["advantages"]
        advantages = (advantages - advantages.mean()) / (advantages.std() + 1e-8) if len(advantages) > 1 else advantages
        ratio = torch.exp(distribution.log_prob(actions) - taken["log_probs"])
        policy_loss = -torch.min(ratio * advantages, ratio.clamp(1 - CLIP, 1 + CLIP) * advantages).mean()
        value_loss = 0.5 * (values - taken["returns"]).pow(2).mean()
        entropy = distribution.entropy().mean()
        loss = policy_loss + VALUE * value_loss - ENTROPY * entropy
        self.optimizer.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_([p for p in self.policy.parameters() if p.requires_grad], MAX_GRAD_NORM)
        self.optimizer.step()
        return {"policy_loss": float(policy_loss.detach()), "value_loss": float(value_loss.detach()), "entropy": float(entropy.detach())}


def make_optimizer(policy: LlarpPolicy) -> torch.optim.Optimizer:
    """AdamW (the paper's) over the parameters that train: the adapters, and the LM for scratch:."""
    return torch.optim.AdamW([p for p in policy.parameters() if p.requires_grad], lr=policy.spec.learning_rate)


def _by_length(segments: list[Segment], pad_id: int) -> list[list[Segment]]:
    """A minibatch's episodes in GROUPS runs of like length (instruction and observations): each LM call pads to its own longest."""
    order = sorted(segments, key=lambda s: int((s.instruction != pad_id).sum()) + len(s.history["feedback"]))
    return [[order[i] for i in part] for part in np.array_split(np.arange(len(order)), min(GROUPS, len(order)))]


def _pad(array: np.ndarray, length: int) -> np.ndarray:
    out = np.zeros((length, *array.shape[1:]), array.dtype)
    out[: len(array)] = array
    return out


def vector_env(data: Any, envs: int, vocabulary: Vocabulary, tokenizer: Tokenizer, spec: LlarpSpec,
               catalogue: Catalogue) -> LanguageRearrangementVectorEnv:
    """The batched env with the policy's tokenizer and lengths, autoresetting in the same step (each step a real transition)."""
    return LanguageRearrangementVectorEnv(data, num_envs=envs, vocabulary=vocabulary, instruction_tokens=tokenizer,
                                          instruction_length=spec.instruction_length, feedback_length=spec.feedback_length,
                                          catalogue=catalogue, autoreset_mode="SameStep")
