"""Behaviour cloning: maximise the log-probability of the expert's skill under the masked policy, epoch by epoch.

The steps live as compact arrays (replay.Steps); each text is tokenized once, and a batch gathers its
rows into the wrapper's observation format, so the policy sees exactly what TokenObservation gives an
agent. Batch order comes from a generator seeded by (seed, epoch): an epoch is the same whether the
run went straight through or resumed before it, and the same seed gives the same losses on CPU.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import torch
from sb3_contrib.common.maskable.policies import MaskableMultiInputActorCriticPolicy

from langbench.env.wrappers import ObservationEncoder
from langbench.learn.replay import VIEW_KEYS, Steps

BATCH_SIZE = 512
EPOCH_METRICS = ("epoch", "loss", "accuracy", "samples", "samples_per_second", "seconds")


@dataclass
class StepTensors:
    """Steps as torch tensors, with each distinct text tokenized once."""

    instruction_tokens: torch.Tensor
    instruction_row: torch.Tensor
    feedback_tokens: torch.Tensor
    feedback_row: torch.Tensor
    view: dict[str, torch.Tensor]
    mask: torch.Tensor
    label: torch.Tensor

    def __len__(self) -> int:
        return len(self.label)

    def observations(self, rows: torch.Tensor) -> dict[str, torch.Tensor]:
        """The wrapper's observation arrays for the given rows."""
        batch = {"instruction": self.instruction_tokens[self.instruction_row[rows]], "feedback": self.feedback_tokens[self.feedback_row[rows]]}
        batch.update({key: value[rows] for key, value in self.view.items()})
        return batch


def step_tensors(steps: Steps, encoder: ObservationEncoder) -> StepTensors:
    def tokens(indices: np.ndarray, tokenize: Callable[[str], np.ndarray]) -> tuple[torch.Tensor, torch.Tensor]:
        distinct, rows = np.unique(indices, return_inverse=True)
        table = np.stack([tokenize(steps.texts[i]) for i in distinct]) if len(distinct) else np.zeros((0, 1), np.int64)
        return torch.from_numpy(table), torch.from_numpy(rows.astype(np.int64))

    instruction = tokens(steps.instruction, lambda text: encoder.instruction_tokens.encode(text, encoder.instruction_length))
    feedback = tokens(steps.feedback, lambda text: encoder.vocabulary.encode(text, encoder.feedback_length))
    view = {key: torch.from_numpy(steps.view[key].astype(np.int64)) for key in VIEW_KEYS}
    return StepTensors(*instruction, *feedback, view, torch.from_numpy(steps.mask), torch.from_numpy(steps.label.astype(np.int64)))


def batch_order(data: StepTensors, seed: int, epoch: int) -> torch.Tensor:
    """Every row once, the steps of one instruction side by side and the instructions in random order.

    Each instruction is then encoded once per batch rather than once per step (ObservationFeatures
    encodes the distinct ones): about four times less work for the text encoder.
    """
    generator = torch.Generator().manual_seed(seed * 100_003 + epoch)
    shuffled = torch.randperm(len(data), generator=generator)
    rank = torch.randperm(len(data.instruction_tokens), generator=generator)[data.instruction_row]
    return shuffled[torch.argsort(rank[shuffled], stable=True)]


def train_epoch(policy: MaskableMultiInputActorCriticPolicy, data: StepTensors, seed: int, epoch: int,
                on_batch: Callable[[int], None] | None = None) -> dict[str, float]:
    """One pass over the data in the order (seed, epoch) fixes; the mean loss and accuracy, samples per second."""
    policy.set_training_mode(True)
    order = batch_order(data, seed, epoch)
    started, loss_sum, correct = time.perf_counter(), 0.0, 0
    for start in range(0, len(data), BATCH_SIZE):
        rows = order[start : start + BATCH_SIZE]
        distribution = policy.get_distribution(data.observations(rows), action_masks=data.mask[rows])
        labels = data.label[rows]
        loss = -distribution.log_prob(labels).mean()
        policy.optimizer.zero_grad()
        loss.backward()
        policy.optimizer.step()
        loss_sum += float(loss.detach()) * len(rows)
        correct += int((distribution.distribution.probs.argmax(1) == labels).sum())
        if on_batch:
            on_batch(len(rows))
    seconds = time.perf_counter() - started
    return {"epoch": epoch, "loss": loss_sum / max(len(data), 1), "accuracy": correct / max(len(data), 1), "samples": len(data),
            "samples_per_second": len(data) / seconds if seconds else 0.0, "seconds": seconds}
