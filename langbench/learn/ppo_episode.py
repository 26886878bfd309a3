"""PPO for the episode policy (learn/recurrent.py): its GRU state and memory carried through the rollout, each update replaying whole rows.

No library PPO is both masked and recurrent (sb3-contrib's MaskablePPO keeps no state, its RecurrentPPO
no masks), and neither carries a state that is a dict of memory tensors. This is learn.ppo's masked PPO
with the state kept: acting calls `policy.step` on every copy at once, with each copy's state (GRU,
instruction encoding, memory of the episode) and whether its step starts an episode; an update runs
`policy.sequence` over each copy's whole rollout from the state it had at the rollout's start (the GRU
state as acting left it, as RecurrentPPO does; the instruction encoded again, so the text encoder
learns), in minibatches of whole copies of about `batch_size` steps. Dropout is off throughout, so the
update's log-probabilities are the rollout's. `--init` of a BC or DAgger run starts from its weights (its
value head, which BC never trains, as BC left it). The policy stays on the CPU: its memory tables live there.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import torch

from langbench.env.vector import LanguageRearrangementVectorEnv
from langbench.learn.ppo import PPOSettings, RolloutTrainer, descend, gae, mean_terms, sample
from langbench.learn.recurrent import EpisodePolicy, State


def _rows(state: State, rows: torch.Tensor | np.ndarray) -> State:
    return {key: value[rows] for key, value in state.items()}


class EpisodeTrainer(RolloutTrainer):
    """PPO's state across rollouts for the episode policy: the env, the policy and its Adam optimizer, every copy's policy state.

    Copy i of the env is seeded seed + i; actions and minibatch orders are drawn from one torch
    generator seeded `seed`; the policy's initial weights are the caller's.
    """

    def __init__(self, env: LanguageRearrangementVectorEnv, policy: EpisodePolicy, settings: PPOSettings, seed: int) -> None:
        self.env, self.settings, self.policy = env, settings, policy
        policy.train(False)  # no dropout: the update recomputes the very distribution the rollout drew from
        self.optimizer = torch.optim.Adam(policy.parameters(), lr=settings.learning_rate, eps=1e-5, fused=True)
        self.generator = torch.Generator().manual_seed(seed)
        self.timesteps, self.updates = 0, 0
        env.reset(seed=seed)
        self.returns = np.zeros(env.num_envs)  # each copy's return so far in its episode
        self.state = policy.initial_state(env.num_envs)
        self.starts = np.ones(env.num_envs, bool)  # whether each copy's next step is its episode's first

    def _rollout(self) -> tuple[dict[str, Any], list[float], list[float]]:
        env, settings, n = self.env, self.settings, self.env.num_envs
        observations = env.observations()
        shape = (settings.rollout, n)
        stored = {key: np.zeros((settings.rollout, *value.shape), value.dtype) for key, value in observations.items()}
        masks, starts = np.zeros((*shape, len(env.actions)), bool), np.zeros(shape, bool)
        actions, rewards, dones = np.zeros(shape, np.int64), np.zeros(shape, np.float32), np.zeros(shape, bool)
        log_probs, values = torch.zeros(shape), torch.zeros(shape)
        first_state = {key: value.clone() for key, value in self.state.items()}
        successes: list[float] = []
        returns: list[float] = []
        for t in range(settings.rollout):
            for key, array in stored.items():
                array[t] = observations[key]
            masks[t], starts[t] = env.action_masks(), self.starts
            with torch.no_grad():
                logits, values[t], self.state = self.policy.step({key: torch.from_numpy(array[t]) for key, array in stored.items()}, self.state,
                                                                 torch.from_numpy(starts[t]), torch.from_numpy(masks[t]))
                action, log_probs[t] = sample(logits, self.generator)
            actions[t] = action.numpy()
            observations, rewards[t], dones[t] = self._step_env(actions[t], successes, returns)
            self.starts = dones[t].copy()  # same-step autoreset: a copy that ended already shows its next episode
        with torch.no_grad():
            last = self.policy.step({key: torch.from_numpy(value) for key, value in observations.items()}, self.state,
                                    torch.from_numpy(self.starts), torch.from_numpy(env.action_masks()))[1]
        advantages = gae(torch.from_numpy(rewards), values, torch.from_numpy(dones), last, settings.gamma, settings.gae_lambda)
        rollout = {"observations": stored, "masks": masks, "starts": starts, "state": first_state, "actions": torch.from_numpy(actions),
                   "log_probs": log_probs, "advantages": advantages, "returns": advantages + values}
        return rollout, successes, returns

    def _update(self, rollout: Mapping[str, Any]) -> dict[str, float]:
        """`epochs` passes over the copies in minibatches of whole rows: [copies, rollout] arrays through `policy.sequence`."""
        settings, n = self.settings, self.env.num_envs
        observations = {key: torch.from_numpy(np.ascontiguousarray(np.swapaxes(value, 0, 1))) for key, value in rollout["observations"].items()}
        masks = torch.from_numpy(np.ascontiguousarray(np.swapaxes(rollout["masks"], 0, 1)))
        starts = torch.from_numpy(np.ascontiguousarray(rollout["starts"].T))
        taken = {key: rollout[key].T.contiguous() for key in ("actions", "log_probs", "advantages", "returns")}
        copies = max(1, settings.batch_size // settings.rollout)
        terms = []
        for _ in range(settings.epochs):
            order = torch.randperm(n, generator=self.generator)
            for start in range(0, n, copies):
                rows = order[start : start + copies]
                state = _rows(rollout["state"], rows)
                state["instruction"] = self.policy.encode_instruction(observations["instruction"][rows, 0])  # today's weights
                logits, values, _ = self.policy.sequence(_rows(observations, rows), state, starts[rows], masks[rows])
                terms.append(descend(self.policy, self.optimizer, settings, logits.flatten(0, 1), values.flatten(),
                                     {key: value[rows].flatten() for key, value in taken.items()}))
        self.updates += 1
        return mean_terms(terms)

    def _own_state(self) -> dict[str, Any]:
        return {"state": {key: value.clone() for key, value in self.state.items()}, "starts": torch.from_numpy(self.starts.copy())}

    def _restore_own(self, saved: Mapping[str, Any]) -> None:
        self.state = {key: value.clone() for key, value in saved["state"].items()}
        self.starts = saved["starts"].numpy().copy()
