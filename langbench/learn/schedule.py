"""Every setting BC and DAgger train with, recorded in config.json's `training` and read from there.

Without `epochs`, BC trains until the loss on held-out train episodes (every `held_out_every`-th
plan, never trained on, nor is its detoured copy: bc.split_held_out) has not improved for `patience` epochs and `patience_samples` samples (a
small dataset's epoch is a few updates), or `max_samples` samples have been seen, and keeps the weights of its best held-out epoch: small data is trained to the end and large
data stops at the budget. The CLI and bench/learn.py both use these defaults.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

from langbench.errors import LangbenchError

BUDGETS = ("epochs", "dagger_rounds", "dagger_steps")  # may grow when a run is resumed, so not part of its identity


@dataclass(frozen=True)
class Hyperparameters:
    """BC: episodes per batch, gradient clipping and the stopping rule; DAgger: rounds, labelled steps and epochs a round."""

    batch_episodes: int = 64
    gradient_clip: float = 1.0
    epochs: int | None = None  # None: until the held-out loss stops improving or max_samples
    max_samples: int = 2_500_000  # checked at an epoch's end: 2 epochs at 150,000 episodes, where a third never improved the held-out loss
    patience: int = 3  # epochs without a better held-out loss, and at least patience_samples samples since the best
    patience_samples: int = 100_000
    held_out_every: int = 20
    detours: bool = True  # also train on each plan replayed with detours (learn.replay), BC and DAgger's round 0
    dagger_rounds: int = 4  # round 0 is BC on the stored plans
    dagger_steps: int = 2_000  # labelled learner steps a round
    dagger_epochs: int = 2  # epochs over the aggregate a round

    def __post_init__(self) -> None:
        for name in ("epochs", "dagger_rounds", "dagger_steps"):
            value = getattr(self, name)
            if value is not None and value < 1:
                flag = {"epochs": "--epochs", "dagger_rounds": "--epochs (DAgger rounds)", "dagger_steps": "--steps"}[name]
                raise LangbenchError(f"{flag} {value}: give at least 1, or leave it out for the default")

    def finished(self, epochs: int, samples: int, stale: int, since_best: int) -> bool:
        """Whether BC stops after `epochs` epochs and `samples` samples, `stale` epochs and `since_best` samples past its best."""
        if self.epochs is not None:
            return epochs >= self.epochs
        return samples >= self.max_samples or (stale >= self.patience and since_best >= self.patience_samples)

    def to_json(self) -> dict[str, Any]:
        return asdict(self)

    def identity(self) -> dict[str, Any]:
        return {key: value for key, value in asdict(self).items() if key not in BUDGETS}
