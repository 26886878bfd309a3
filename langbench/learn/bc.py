"""Behaviour cloning on whole episodes: maximise the log-probability of the expert's skills along each episode.

The steps live as compact arrays (replay.Steps); each text is tokenized once, and a batch gathers the
steps of `batch_episodes` episodes into [episodes, time] observation arrays (padding past an episode's
end is left out of the loss), so the episode policy carries its state through each episode exactly as
it does when it acts. Batch order and dropout come from generators seeded by (seed, epoch): an epoch is the same
whether the run went straight through or resumed before it, and the same seed gives the same losses.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np
import torch
from torch.nn import functional as F

from langbench.env.wrappers import ObservationEncoder
from langbench.learn.recurrent import EpisodePolicy
from langbench.learn.replay import VIEW_KEYS, Steps
from langbench.learn.schedule import Hyperparameters

EPOCH_METRICS = ("epoch", "loss", "accuracy", "held_out_loss", "held_out_accuracy", "samples", "samples_per_second", "seconds")


@dataclass
class EpisodeTensors:
    """Steps as torch tensors, each distinct text tokenized once, with where each episode's steps start and how many."""

    instruction_tokens: torch.Tensor
    instruction_row: torch.Tensor
    feedback_tokens: torch.Tensor
    feedback_row: torch.Tensor
    view: dict[str, torch.Tensor]
    mask: torch.Tensor
    label: torch.Tensor
    first: torch.Tensor  # [episodes] the row of each episode's first step
    length: torch.Tensor  # [episodes]

    @property
    def samples(self) -> int:
        return int(self.length.sum())

    def batch(self, episodes: torch.Tensor) -> tuple[dict[str, torch.Tensor], torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
        """The episodes' steps as [B, T] arrays: observations, episode starts, masks, labels, and which steps are real."""
        length = self.length[episodes]
        offsets = torch.arange(int(length.max()))
        valid = offsets[None] < length[:, None]
        rows = self.first[episodes, None] + torch.minimum(offsets[None], length[:, None] - 1)
        observations = {"instruction": self.instruction_tokens[self.instruction_row[rows]], "feedback": self.feedback_tokens[self.feedback_row[rows]]}
        observations.update({key: value[rows] for key, value in self.view.items()})
        return observations, offsets[None].expand_as(rows) == 0, self.mask[rows], self.label[rows], valid


def episode_tensors(steps: Steps, encoder: ObservationEncoder) -> EpisodeTensors:
    """The steps as tensors; an episode is a run of consecutive rows with one episode number."""
    def tokens(indices: np.ndarray, tokenize: Callable[[str], np.ndarray]) -> tuple[torch.Tensor, torch.Tensor]:
        distinct, rows = np.unique(indices, return_inverse=True)
        table = np.stack([tokenize(steps.texts[i]) for i in distinct]) if len(distinct) else np.zeros((0, 1), np.int64)
        return torch.from_numpy(table), torch.from_numpy(rows.astype(np.int64))

    instruction = tokens(steps.instruction, lambda text: encoder.instruction_tokens.encode(text, encoder.instruction_length))
    feedback = tokens(steps.feedback, lambda text: encoder.vocabulary.encode(text, encoder.feedback_length))
    view = {key: torch.from_numpy(steps.view[key].astype(np.int64)) for key in VIEW_KEYS}
    first = np.flatnonzero(np.diff(steps.episode, prepend=-1) != 0) if len(steps) else np.zeros(0, np.int64)
    length = np.diff(np.append(first, len(steps)))
    return EpisodeTensors(*instruction, *feedback, view, torch.from_numpy(steps.mask), torch.from_numpy(steps.label.astype(np.int64)),
                          torch.from_numpy(first.astype(np.int64)), torch.from_numpy(length.astype(np.int64)))


def held_out(episodes: int, every: int) -> np.ndarray:
    """Which episodes BC keeps out of training to decide when to stop: every `every`-th one (the last one below `every`)."""
    keep = np.zeros(episodes, bool)
    keep[every - 1 :: every] = True
    if not keep.any() and episodes >= 2:
        keep[-1] = True
    return keep


def split_held_out(plans: int, replays: int, every: int) -> tuple[torch.Tensor, torch.Tensor]:
    """The episodes BC trains on and those its stopping rule is judged on, of `replays` episodes that are the
    `plans` plans and then each plan's detoured copy: a held-out plan's copy is kept out of training too, and
    only the plans judge, since a detour's wrong turns are no one's to predict."""
    held = np.tile(held_out(plans, every), replays // max(plans, 1))
    judged = held & (np.arange(len(held)) < plans)
    return torch.from_numpy(np.flatnonzero(~held)), torch.from_numpy(np.flatnonzero(judged))


def _batches(episodes: torch.Tensor, size: int, generator: torch.Generator | None) -> Iterator[torch.Tensor]:
    order = episodes[torch.randperm(len(episodes), generator=generator)] if generator is not None else episodes
    for start in range(0, len(order), size):
        yield order[start : start + size]


def _loss(policy: EpisodePolicy, data: EpisodeTensors, episodes: torch.Tensor) -> tuple[torch.Tensor, int, int]:
    """The summed negative log-likelihood of the batch's real steps, its correct argmaxes and its step count."""
    observations, starts, masks, labels, valid = data.batch(episodes)
    logits, _, _ = policy.sequence(observations, policy.initial_state(len(episodes)), starts, masks)
    logits, labels = logits[valid], labels[valid]
    return F.cross_entropy(logits, labels, reduction="sum"), int((logits.argmax(1) == labels).sum()), len(labels)


def train_epoch(policy: EpisodePolicy, data: EpisodeTensors, episodes: torch.Tensor, hyper: Hyperparameters, seed: int, epoch: int,
                on_batch: Callable[[int], None] | None = None) -> dict[str, float]:
    """One pass over `episodes` in the order (seed, epoch) fixes; the mean loss and accuracy a step, samples per second."""
    policy.train()
    generator = torch.Generator().manual_seed(seed * 100_003 + epoch)
    started, loss_sum, correct, samples = time.perf_counter(), 0.0, 0, 0
    with torch.random.fork_rng():
        torch.manual_seed(seed * 100_003 + epoch)  # dropout's masks too: a resumed run repeats the straight run's epoch
        for batch in _batches(episodes, hyper.batch_episodes, generator):
            loss, right, count = _loss(policy, data, batch)
            policy.optimizer.zero_grad()
            (loss / count).backward()
            torch.nn.utils.clip_grad_norm_(policy.parameters(), hyper.gradient_clip)
            policy.optimizer.step()
            loss_sum, correct, samples = loss_sum + float(loss.detach()), correct + right, samples + count
            if on_batch:
                on_batch(count)
    seconds = time.perf_counter() - started
    return {"epoch": epoch, "loss": loss_sum / max(samples, 1), "accuracy": correct / max(samples, 1), "samples": samples,
            "samples_per_second": samples / seconds if seconds else 0.0, "seconds": seconds}


def evaluate(policy: EpisodePolicy, data: EpisodeTensors, episodes: torch.Tensor, hyper: Hyperparameters) -> tuple[float, float]:
    """The mean loss and accuracy a step on `episodes` (nan for none), without training."""
    policy.eval()
    loss_sum, correct, samples = 0.0, 0, 0
    with torch.no_grad():
        for batch in _batches(episodes, 4 * hyper.batch_episodes, None):
            loss, right, count = _loss(policy, data, batch)
            loss_sum, correct, samples = loss_sum + float(loss), correct + right, samples + count
    return (loss_sum / samples, correct / samples) if samples else (float("nan"), float("nan"))
