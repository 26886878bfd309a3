"""A trained run as an agent: `evaluate --agent learned --checkpoint RUN` plays it like any other agent.

The agent reads only the observation (instruction, symbolic view, feedback) through the same
ObservationEncoder the trainers used, keeps its memory of the episode there, and takes the most likely
unmasked skill (greedy, the default) or samples one with the evaluation's generator.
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
from langbench.learn.encoders import SCRATCH, load_hf
from langbench.learn.policy import PolicySpec, build_policy
from langbench.learn.rundir import Run
from langbench.world import Catalogue, load_catalogue


def observation_encoder(spec: PolicySpec, vocabulary: Vocabulary, catalogue: Catalogue) -> ObservationEncoder:
    """The encoder a policy reads its observations through: the run's vocabulary, its instruction tokenizer and lengths."""
    tokenizer: Tokenizer = vocabulary if spec.text_encoder == SCRATCH else load_hf(spec.text_encoder)[1]
    return ObservationEncoder(catalogue, vocabulary, tokenizer, spec.instruction_length, spec.feedback_length)


@dataclass
class LoadedPolicy:
    """A run's policy with the encoder that feeds it."""

    run: Run
    policy: MaskableMultiInputActorCriticPolicy
    encoder: ObservationEncoder


def load_policy(path: Path, catalogue: Catalogue | None = None) -> LoadedPolicy:
    """The policy of a run directory as its last checkpoint left it (refuses another version or action space)."""
    catalogue = catalogue or load_catalogue()
    run = Run.open(path, action_space_names(catalogue))
    encoder = observation_encoder(run.config.policy, run.vocabulary, catalogue)
    policy = build_policy(run.config.policy, encoder.space, spaces.Discrete(len(encoder.actions)))
    checkpoint = run.checkpoint()
    try:
        policy.load_state_dict(checkpoint["policy"])
    except (KeyError, RuntimeError) as exc:
        raise LangbenchError(f"the checkpoint does not fit the policy config.json describes ({str(exc).splitlines()[0]})", path) from None
    policy.set_training_mode(False)
    return LoadedPolicy(run, policy, encoder)


def choose(policy: MaskableMultiInputActorCriticPolicy, arrays: Mapping[str, Any], mask: np.ndarray, greedy: bool,
           rng: np.random.Generator) -> int:
    """The most likely unmasked skill, or one drawn from the masked distribution with `rng`."""
    with torch.no_grad():  # the actor's logits straight from its layers: no distribution objects for one row
        observation = {key: torch.as_tensor(np.asarray(value))[None] for key, value in arrays.items()}
        logits = policy.action_net(policy.mlp_extractor.forward_actor(policy.extract_features(observation)))[0].numpy()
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

    def reset(self, observation: Mapping[str, Any], info: Mapping[str, Any]) -> None:
        self.encoder.reset()

    def act(self, observation: Mapping[str, Any]) -> int:
        action = choose(self.loaded.policy, self.encoder.encode(observation), self.encoder.action_mask(observation), self.greedy, self.rng)
        self.encoder.record(action)
        return action


def learned_agent_factory(path: Path, greedy: bool = True) -> Any:
    """An agent factory (action_names, rng) -> LearnedAgent over the run at `path`; torch on one thread, as in training."""
    torch.set_num_threads(1)
    return functools.partial(LearnedAgent, loaded=load_policy(path), greedy=greedy)
