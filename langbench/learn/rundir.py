"""A run directory: config.json that rebuilds the policy, vocabulary.json, checkpoint.pt and metrics.csv.

A new run is assembled in a hidden sibling with its first checkpoint (step 0) and renamed into place,
so RUN is either absent or complete; every later write goes to a temporary file that is renamed over
the old one. Opening a run refuses, in one line, a directory that is not a run, a checkpoint written
by another langbench version or run format, and one trained for another action space.
"""

from __future__ import annotations

import csv
import io
import json
import os
import shutil
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import torch

from langbench import __version__
from langbench.env.wrappers import Vocabulary
from langbench.errors import LangbenchError
from langbench.files import atomic_write
from langbench.learn.policy import PolicySpec
from langbench.learn.schedule import Hyperparameters

RUN_FORMAT = 1
CONFIG, VOCABULARY, CHECKPOINT, METRICS = "config.json", "vocabulary.json", "checkpoint.pt", "metrics.csv"


@dataclass(frozen=True)
class RunConfig:
    """What a run was asked to do (config.json); `identity()` must match for a rerun to resume it."""

    algo: str
    seed: int
    data: str
    episodes: int
    policy: PolicySpec
    action_names: tuple[str, ...]
    init: str | None = None
    training: Hyperparameters = Hyperparameters()
    version: str = __version__
    format: int = RUN_FORMAT

    def identity(self) -> dict[str, Any]:
        return {"algo": self.algo, "seed": self.seed, "data": self.data, "episodes": self.episodes,
                "policy": self.policy.to_json(), "init": self.init, "training": self.training.identity()}

    def to_json(self) -> dict[str, Any]:
        return {**self.identity(), "training": self.training.to_json(), "action_names": list(self.action_names),
                "version": self.version, "format": self.format}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> "RunConfig":
        return cls(data["algo"], int(data["seed"]), data["data"], int(data["episodes"]), PolicySpec.from_json(data["policy"]),
                   tuple(data["action_names"]), data.get("init"), Hyperparameters(**data["training"]), data["version"], int(data["format"]))


def _torch_bytes(state: Mapping[str, Any]) -> bytes:
    buffer = io.BytesIO()
    torch.save(dict(state), buffer)
    return buffer.getvalue()


class Run:
    """An open run directory."""

    def __init__(self, path: Path, config: RunConfig, vocabulary: Vocabulary) -> None:
        self.path, self.config, self.vocabulary = path, config, vocabulary

    @classmethod
    def create(cls, path: Path, config: RunConfig, vocabulary: Vocabulary, checkpoint: Mapping[str, Any], header: Sequence[str]) -> "Run":
        """Write a complete run (config, vocabulary, step-0 checkpoint, empty metrics) next to `path`, then rename it in."""
        staging = path.with_name(f".{path.name}.staging")
        shutil.rmtree(staging, ignore_errors=True)
        staging.mkdir(parents=True)
        (staging / CONFIG).write_text(json.dumps(config.to_json(), indent=2) + "\n", encoding="utf-8")
        (staging / VOCABULARY).write_text(json.dumps(vocabulary.to_json()) + "\n", encoding="utf-8")
        (staging / CHECKPOINT).write_bytes(_torch_bytes(checkpoint))
        (staging / METRICS).write_text(",".join(header) + "\n", encoding="utf-8")
        if path.exists():
            path.rmdir()  # only ever an empty directory here (the caller checked)
        os.replace(staging, path)
        return cls(path, config, vocabulary)

    @classmethod
    def open(cls, path: Path, action_names: Sequence[str] | None = None) -> "Run":
        """A finished or resumable run; refuses another version, format or action space in one line."""
        try:
            data = json.loads((path / CONFIG).read_text(encoding="utf-8"))
            config = RunConfig.from_json(data)
            vocabulary = Vocabulary.from_json(json.loads((path / VOCABULARY).read_text(encoding="utf-8")))
        except FileNotFoundError as exc:
            raise LangbenchError(f"not a langbench run directory (no {Path(exc.filename).name})", path) from None
        except (json.JSONDecodeError, KeyError, TypeError, ValueError) as exc:
            raise LangbenchError(f"{CONFIG} or {VOCABULARY} is not a run's ({type(exc).__name__}: {exc})", path) from None
        except LangbenchError as exc:
            raise LangbenchError(exc.message, path / CONFIG) from None
        if config.format != RUN_FORMAT or config.version != __version__:
            raise LangbenchError(f"checkpoint written by langbench {config.version} (run format {config.format}); this is langbench "
                                 f"{__version__} (run format {RUN_FORMAT}): train it again", path / CONFIG)
        if action_names is not None and tuple(action_names) != config.action_names:
            raise LangbenchError(f"checkpoint trained for another action space ({len(config.action_names)} skills, not these "
                                 f"{len(action_names)}{_first_difference(config.action_names, tuple(action_names))})", path / CONFIG)
        return cls(path, config, vocabulary)

    def checkpoint(self) -> dict[str, Any]:
        try:
            return torch.load(self.path / CHECKPOINT, map_location="cpu", weights_only=False)
        except (OSError, RuntimeError, EOFError) as exc:
            raise LangbenchError(f"cannot read the checkpoint ({str(exc).splitlines()[0]})", self.path / CHECKPOINT) from None

    def save_checkpoint(self, state: Mapping[str, Any]) -> None:
        atomic_write(self.path / CHECKPOINT, _torch_bytes(state))

    def metrics(self) -> list[dict[str, str]]:
        with open(self.path / METRICS, encoding="utf-8", newline="") as stream:
            return list(csv.DictReader(stream))

    def record(self, rows: Sequence[Mapping[str, Any]], header: Sequence[str]) -> None:
        """Rows appended to metrics.csv, rewritten whole and atomically (so it matches the checkpoint saved after it)."""
        buffer = io.StringIO()
        writer = csv.DictWriter(buffer, fieldnames=list(header), lineterminator="\n")
        writer.writeheader()
        writer.writerows([*self.metrics(), *rows])
        atomic_write(self.path / METRICS, buffer.getvalue().encode("utf-8"))

    def write_file(self, name: str, data: bytes) -> None:
        atomic_write(self.path / name, data)


def _first_difference(ours: tuple[str, ...], theirs: tuple[str, ...]) -> str:
    for index, (a, b) in enumerate(zip(ours, theirs)):
        if a != b:
            return f"; skill {index} is {a!r} there, {b!r} here"
    return ""
