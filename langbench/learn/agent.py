"""A trained run as an agent: `evaluate --agent learned --checkpoint RUN` plays it like any other agent.

The agent reads only the observation (instruction, symbolic view, feedback) through the same
ObservationEncoder the trainers used; the episode policy carries its state (GRU state and memory of
the episode) from step to step and starts afresh at each reset. It takes the most likely unmasked skill
(greedy, the default) or samples one with the evaluation's generator.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from gymnasium import spaces
from sb3_contrib.common.maskable.policies import MaskableMultiInputActorCriticPolicy

from langbench.env.actions import action_space_names
from langbench.env.wrappers import ObservationEncoder, Tokenizer, Vocabulary
from langbench.errors import LangbenchError
from langbench.learn.encoders import BAG, SCRATCH, HashedNgrams, load_hf
from langbench.learn.policy import PolicySpec, build_sb3_policy
from langbench.learn.ppo_policy import BagPolicy
from langbench.learn.recurrent import EpisodePolicy, State
from langbench.learn.rundir import Run
from langbench.world import Catalogue, load_catalogue


def observation_encoder(spec: PolicySpec, vocabulary: Vocabulary, catalogue: Catalogue) -> ObservationEncoder:
    """The encoder a policy reads its observations through: the run's vocabulary, its instruction tokenizer and lengths."""
    if spec.text_encoder == BAG:
        tokenizer: Tokenizer = HashedNgrams()
    else:
        tokenizer = vocabulary if spec.text_encoder == SCRATCH else load_hf(spec.text_encoder)[1]
    return ObservationEncoder(catalogue, vocabulary, tokenizer, spec.instruction_length, spec.feedback_length)


Policy = EpisodePolicy | BagPolicy | MaskableMultiInputActorCriticPolicy


def build_policy(spec: PolicySpec, encoder: ObservationEncoder, catalogue: Catalogue) -> Policy:
    """A fresh policy of the spec's architecture (weights from torch's global generator); the episode policy with its optimizer."""
    if spec.architecture == "sb3":
        return build_sb3_policy(spec, encoder.space, spaces.Discrete(len(encoder.actions)))
    if spec.architecture == "bag":
        return BagPolicy(spec, encoder.space, len(encoder.actions))
    return EpisodePolicy(spec, encoder.space, len(encoder.actions), catalogue)


@dataclass
class LoadedPolicy:
    """A run's policy with the encoder that feeds it."""

    run: Run
    policy: Policy
    encoder: ObservationEncoder


def load_policy(path: Path, catalogue: Catalogue | None = None) -> LoadedPolicy:
    """The policy of a run directory as its last checkpoint left it (refuses another version or action space)."""
    catalogue = catalogue or load_catalogue()
    run = Run.open(path, action_space_names(catalogue))
    encoder = observation_encoder(run.config.policy, run.vocabulary, catalogue)
    policy = build_policy(run.config.policy, encoder, catalogue)
    checkpoint = run.checkpoint()
    weights = checkpoint.get("policy")
    if isinstance(weights, dict) and set(weights) != set(policy.state_dict()):
        missing, extra = sorted(set(policy.state_dict()) - set(weights)), sorted(set(weights) - set(policy.state_dict()))
        raise LangbenchError(f"the checkpoint does not fit the policy config.json describes (missing {', '.join(missing[:3]) or 'nothing'}; "
                             f"not in this policy {', '.join(extra[:3]) or 'nothing'}): a run of another policy layout, train it again", path)
    try:
        policy.load_state_dict(checkpoint["policy"])
    except (KeyError, RuntimeError) as exc:
        raise LangbenchError(f"the checkpoint does not fit the policy config.json describes ({str(exc).splitlines()[0]})", path) from None
    policy.train(False)
    return LoadedPolicy(run, policy, encoder)


class Actor:
    """Plays a policy one observation at a time, keeping the episode policy's state between calls."""

    def __init__(self, policy: Policy) -> None:
        self.policy = policy
        self.state: State = {}
        self.start = True

    def reset(self) -> None:
        self.start = True

    def choose(self, arrays: Mapping[str, Any], mask: np.ndarray, greedy: bool, rng: np.random.Generator) -> int:
        """The most likely unmasked skill, or one drawn from the masked distribution with `rng`."""
        with torch.no_grad():
            observation = {key: torch.as_tensor(np.asarray(value))[None] for key, value in arrays.items()}
            if isinstance(self.policy, EpisodePolicy):
                state = self.policy.initial_state(1) if self.start else self.state
                logits, _, self.state = self.policy.step(observation, state, torch.tensor([self.start]), torch.as_tensor(mask)[None])
                self.start = False
            elif isinstance(self.policy, BagPolicy):
                logits, _ = self.policy(self.policy.instruction(observation["instruction"]), observation, torch.as_tensor(mask)[None])
            else:  # the actor's logits straight from its layers: no distribution objects for one row
                logits = self.policy.action_net(self.policy.mlp_extractor.forward_actor(self.policy.extract_features(observation)))
        return pick(logits[0].numpy(), mask, greedy, rng)


def pick(logits: np.ndarray, mask: np.ndarray, greedy: bool, rng: np.random.Generator) -> int:
    """The argmax of the unmasked logits, or a draw from their softmax with `rng`."""
    logits = np.where(mask, logits.astype(np.float64), -np.inf)
    if greedy:
        return int(logits.argmax())
    probs = np.exp(logits - logits.max())
    return int(rng.choice(len(probs), p=probs / probs.sum()))


class LearnedAgent:
    """Plays a trained policy; built by `learned_agent_factory`, which loads the run once."""

    def __init__(self, action_names: Sequence[str], rng: np.random.Generator, *, loaded: LoadedPolicy, greedy: bool = True) -> None:
        if tuple(action_names) != loaded.run.config.action_names:
            raise LangbenchError("the env's action space differs from the one the checkpoint was trained for", loaded.run.path)
        self.loaded, self.greedy, self.rng = loaded, greedy, rng
        self.encoder = loaded.encoder
        self.actor = Actor(loaded.policy)

    def reset(self, observation: Mapping[str, Any], info: Mapping[str, Any]) -> None:
        self.encoder.reset()
        self.actor.reset()

    def act(self, observation: Mapping[str, Any]) -> int:
        action = self.actor.choose(self.encoder.encode(observation), self.encoder.action_mask(observation), self.greedy, self.rng)
        self.encoder.record(action)
        return action


def learned_agent_factory(path: Path, greedy: bool = True) -> Any:
    """An agent factory (action_names, rng) -> LearnedAgent over the run at `path`; torch on one thread, as in training."""
    torch.set_num_threads(1)
    return functools.partial(LearnedAgent, loaded=load_policy(path), greedy=greedy)
