"""What rebuilds a policy (`PolicySpec`), and 0.4.0's PPO network: sb3-contrib's maskable actor-critic.

BC and DAgger train the episode policy (learn.recurrent, `architecture` recurrent or feedforward); PPO
trains the bag policy (learn.ppo_policy, `architecture` bag). 0.4.0's PPO trained
`MaskableMultiInputActorCriticPolicy` (`architecture` sb3) with `ObservationFeatures` as its feature
extractor: the instruction encoder's output, the mean of the feedback's word embeddings, and an MLP over
the symbolic view (one-hot and counts, as stable-baselines3's preprocessing gives them). It stays as the
baseline bench/vecenv.py and bench/learn.py measure against (runs of 0.4.0 are refused, as every version's).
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

from langbench.errors import LangbenchError
from langbench.learn.encoders import text_module

TEXT_KEYS = ("instruction", "feedback")
ARCHITECTURES = ("recurrent", "feedforward", "bag", "sb3")  # bag: PPO's (learn/ppo_policy.py); sb3: 0.4.0's PPO policy, the benches' baseline
MAX_SIZE = 4096  # a layer's width or a token length past this is not a config.json any run wrote (64 and 128 are)


@dataclass(frozen=True)
class PolicySpec:
    """What rebuilds a policy (config.json's `policy`): the architecture, the text encoder, the token lengths and sizes.

    `memory` (episode policy only) feeds it learn.memory's record of the episode; `core` is the width of
    its step MLP and GRU state, `dropout` the share of that MLP's units dropped while it trains (small
    data overfits without it); `learning_rate` is its Adam optimizer's.
    """

    architecture: str = "recurrent"
    memory: bool = True
    mentions: bool = False
    text_encoder: str = "scratch"
    instruction_length: int = 64
    feedback_length: int = 64
    embed: int = 32
    hidden: int = 64
    core: int = 128
    head: int = 128
    dropout: float = 0.2
    learning_rate: float = 1e-3

    def __post_init__(self) -> None:
        """Refuse what no run writes (another architecture, a negative, zero or absurd size, a rate outside its range) before a layer is built of it."""
        if self.architecture not in ARCHITECTURES:
            raise LangbenchError(f"policy architecture {self.architecture!r}: use one of {', '.join(ARCHITECTURES)}")
        if not isinstance(self.text_encoder, str) or not isinstance(self.memory, bool) or not isinstance(self.mentions, bool):
            raise ValueError(f"policy.text_encoder is {self.text_encoder!r}, policy.memory {self.memory!r} and policy.mentions "
                             f"{self.mentions!r}: a name and true or false")
        if self.mentions and self.text_encoder != "bag":
            raise LangbenchError(f"--mentions reads the bag encoder's hashed words: it needs --text-encoder bag, not {self.text_encoder!r}")
        for name in ("instruction_length", "feedback_length", "embed", "hidden", "core", "head"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or not 1 <= value <= MAX_SIZE:
                raise ValueError(f"policy.{name} is {value!r}, not an integer from 1 to {MAX_SIZE:,}")
        for name, low_open in (("learning_rate", True), ("dropout", False)):
            rate = getattr(self, name)
            if not isinstance(rate, (int, float)) or isinstance(rate, bool) or not (0 < rate <= 1 if low_open else 0 <= rate < 1):
                raise ValueError(f"policy.{name} is {rate!r}, not a number in {'(0, 1]' if low_open else '[0, 1)'}")

    def to_json(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> "PolicySpec":
        """The spec config.json records; a run of the architecture before the episode policy (no `architecture`) is refused."""
        if "architecture" not in data:
            raise LangbenchError("a run of the old feed-forward policy (its config.json names no architecture): train it again")
        return cls(**data)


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


def build_sb3_policy(spec: PolicySpec, observation_space: spaces.Dict, action_space: gym.spaces.Discrete) -> MaskableMultiInputActorCriticPolicy:
    """A fresh PPO policy (random weights drawn from torch's global generator) with its Adam optimizer."""
    return MaskableMultiInputActorCriticPolicy(observation_space, action_space, lambda _: spec.learning_rate, **policy_kwargs(spec))
