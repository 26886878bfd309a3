"""PPO's default policy (`architecture` bag): bags of token embeddings and the symbolic view through a small MLP.

PPO at millions of steps pays the policy's cost per sample at every step, several times over, so this
network reads nothing sequentially. The instruction is the mean of its word embeddings and of its
hashed word pairs (the pairs keep which word follows which), computed by `instruction()` apart from
`forward()`, so the trainer encodes it once per episode and keeps it per env copy. The feedback line is
the mean of its word embeddings. Each categorical part of the symbolic view (location, holding, left,
right, last action, each door's state) is a row of one embedding table summed into the first layer,
what a linear layer over its one-hot code computes, without building the code. Two hidden layers, then
separate policy and value heads; invalid skills get the logit MASKED (zero probability) before the softmax.
"""

from __future__ import annotations

import numpy as np
import torch
from gymnasium import spaces
from torch import nn

from langbench.learn.encoders import SCRATCH, text_module
from langbench.learn.policy import PolicySpec
from langbench.learn.recurrent import MASKED

CODES = ("location", "holding", "left", "right", "last_action")  # Discrete parts of the view, one embedding row each
PAIR_BUCKETS = 8192  # hashed word pairs (the train vocabulary's pairs number a few thousand at most)


class WordBags(nn.Module):
    """An instruction as the mean of its word embeddings next to the mean of its word pairs' (id 0 pads and is skipped)."""

    def __init__(self, vocabulary_size: int, embed: int) -> None:
        super().__init__()
        self.vocabulary_size = vocabulary_size
        self.words = nn.EmbeddingBag(vocabulary_size, embed, mode="mean")
        self.pairs = nn.EmbeddingBag(PAIR_BUCKETS, embed, mode="mean")
        self.output_dim = 2 * embed

    def forward(self, ids: torch.Tensor) -> torch.Tensor:
        ids = ids.long()
        first, second = ids[:, :-1], ids[:, 1:]
        pairs = torch.where((first > 0) & (second > 0), (first * self.vocabulary_size + second) % (PAIR_BUCKETS - 1) + 1, 0)
        return torch.cat([self.words(*packed(ids)), self.pairs(*packed(pairs))], dim=1)


def packed(ids: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Rows of padded ids as EmbeddingBag's flat ids and offsets, the padding left out.

    Cheaper than padded rows: the backward pass of an EmbeddingBag sorts every id it was given,
    and most of a 64-id row is padding.
    """
    present = ids > 0
    ends = present.sum(1).cumsum(0)
    return ids[present], torch.cat([ends.new_zeros(1), ends[:-1]])


class BagPolicy(nn.Module):
    """Masked actor-critic over one observation (no state between steps); see the module docstring."""

    def __init__(self, spec: PolicySpec, space: spaces.Dict, actions: int) -> None:
        super().__init__()
        self.spec, self.actions = spec, actions
        vocabulary = int(space["instruction"].high.max()) + 1
        self.text = WordBags(vocabulary, spec.embed) if spec.text_encoder == SCRATCH else text_module(spec.text_encoder, vocabulary,
                                                                                                      spec.embed, spec.hidden)
        self.feedback = nn.EmbeddingBag(int(space["feedback"].high.max()) + 1, spec.embed, mode="mean")
        sizes = [int(space[key].n) for key in CODES] + [int(n) for n in space["opened"].nvec]
        self.register_buffer("offsets", torch.as_tensor(np.concatenate([[0], np.cumsum(sizes)[:-1]]), dtype=torch.long), persistent=False)
        self.codes = nn.EmbeddingBag(int(sum(sizes)), spec.embed, mode="sum")
        dense = self.text.output_dim + 2 * spec.embed + int(np.prod(space["visible"].shape)) + int(np.prod(space["visited"].shape))
        self.first = nn.Linear(dense, spec.core)
        self.second = nn.Sequential(nn.ReLU(), nn.Linear(spec.core, spec.core), nn.ReLU())
        self.actor = nn.Linear(spec.core, actions)
        self.critic = nn.Linear(spec.core, 1)

    def instruction(self, ids: torch.Tensor) -> torch.Tensor:
        """[N, D]: the encoding of N instructions' ids, what `forward` takes in place of them."""
        return self.text(ids)

    def forward(self, instruction: torch.Tensor, observation: dict[str, torch.Tensor], masks: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Masked logits [N, A] and values [N] of N observations whose instructions `instruction()` encoded."""
        codes = torch.cat([observation[key].long().view(-1, 1) for key in CODES] + [observation["opened"].long()], dim=1) + self.offsets
        dense = torch.cat([instruction, self.feedback(*packed(observation["feedback"].long())), self.codes(codes),
                           torch.log1p(observation["visible"].float()), observation["visited"].float()], dim=1)
        hidden = self.second(self.first(dense))
        return self.actor(hidden).masked_fill(~masks.bool(), MASKED), self.critic(hidden)[:, 0]
