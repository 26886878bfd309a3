"""The policy network: the observation's arrays to features, then sb3-contrib's maskable actor-critic heads.

BC, DAgger and PPO train the same `MaskableMultiInputActorCriticPolicy` with `ObservationFeatures` as
its feature extractor, so a BC checkpoint initialises PPO (`--init`) and one loader plays them all.
The features are the instruction encoder's output, the mean of the feedback's word embeddings, and
an MLP over the symbolic view and the agent's memory (one-hot and counts, as stable-baselines3's
preprocessing gives them).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import gymnasium as gym
import torch
from gymnasium import spaces
from sb3_contrib.common.maskable.policies import MaskableMultiInputActorCriticPolicy
from stable_baselines3.common.preprocessing import get_flattened_obs_dim
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

from langbench.learn.encoders import text_module

TEXT_KEYS = ("instruction", "feedback")
MAX_SIZE = 4096  # a layer's width or a token length past this is not a config.json any run wrote (64 and 128 are)


@dataclass(frozen=True)
class PolicySpec:
    """What rebuilds a policy (config.json's `policy`): the text encoder, the token lengths and the layer sizes."""

    text_encoder: str = "scratch"
    instruction_length: int = 64
    feedback_length: int = 64
    embed: int = 32
    hidden: int = 64
    head: int = 128
    learning_rate: float = 1e-3

    def __post_init__(self) -> None:
        """Refuse what no run writes (a negative, zero or absurd size, a rate that is not in (0, 1]) before a layer is built of it."""
        if not isinstance(self.text_encoder, str):
            raise ValueError(f"policy.text_encoder is {self.text_encoder!r}, not a name")
        for name in ("instruction_length", "feedback_length", "embed", "hidden", "head"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or not 1 <= value <= MAX_SIZE:
                raise ValueError(f"policy.{name} is {value!r}, not an integer from 1 to {MAX_SIZE:,}")
        rate = self.learning_rate
        if not isinstance(rate, (int, float)) or isinstance(rate, bool) or not 0 < rate <= 1:
            raise ValueError(f"policy.learning_rate is {rate!r}, not a number in (0, 1]")

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


class ObservationFeatures(BaseFeaturesExtractor):
    """Instruction, feedback and symbolic view of a preprocessed Dict observation as one feature vector."""

    def __init__(self, observation_space: spaces.Dict, text_encoder: str, embed: int, hidden: int) -> None:
        instruction_size = int(observation_space["instruction"].high.max()) + 1
        feedback_size = int(observation_space["feedback"].high.max()) + 1
        self.symbolic_keys = tuple(key for key in observation_space.spaces if key not in TEXT_KEYS)
        symbolic = sum(get_flattened_obs_dim(observation_space[key]) for key in self.symbolic_keys)
        text = text_module(text_encoder, instruction_size, embed, hidden)
        super().__init__(observation_space, features_dim=text.output_dim + embed + hidden)
        self.text = text
        self.feedback = nn.EmbeddingBag(feedback_size, embed, mode="mean", padding_idx=0)
        self.symbolic = nn.Sequential(nn.Linear(symbolic, hidden), nn.ReLU())

    def forward(self, observations: dict[str, torch.Tensor]) -> torch.Tensor:
        ids = observations["instruction"].long()
        distinct, rows = torch.unique(ids, dim=0, return_inverse=True)  # a batch holds few instructions: encode each once
        instruction = self.text(distinct)[rows]
        feedback = self.feedback(observations["feedback"].long())
        view = torch.cat([observations[key].float().flatten(1) for key in self.symbolic_keys], dim=1)
        return torch.cat([instruction, feedback, self.symbolic(view)], dim=1)


def policy_kwargs(spec: PolicySpec) -> dict[str, Any]:
    """The keyword arguments that build the policy, for the policy class or MaskablePPO(policy_kwargs=...)."""
    return {
        "features_extractor_class": ObservationFeatures,
        "features_extractor_kwargs": {"text_encoder": spec.text_encoder, "embed": spec.embed, "hidden": spec.hidden},
        "net_arch": {"pi": [spec.head], "vf": [spec.head]},
        "ortho_init": False,  # SB3's orthogonal init would overwrite a pretrained text encoder's weights
    }


def build_policy(spec: PolicySpec, observation_space: spaces.Dict, action_space: gym.spaces.Discrete) -> MaskableMultiInputActorCriticPolicy:
    """A fresh policy (random weights drawn from torch's global generator) with its Adam optimizer."""
    return MaskableMultiInputActorCriticPolicy(observation_space, action_space, lambda _: spec.learning_rate, **policy_kwargs(spec))
