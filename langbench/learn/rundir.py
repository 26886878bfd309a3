"""A run directory: config.json that rebuilds the policy, vocabulary.json, checkpoint.safetensors and metrics.csv.

A new run is assembled in a hidden sibling with its first checkpoint (step 0) and renamed into place,
so RUN is either absent or complete; every later write goes to a temporary file that is renamed over
the old one. Opening a run refuses, in one line, a directory that is not a run, a checkpoint written
by another langbench version or run format, and one trained for another action space. The checkpoint
is data only (learn/checkpoint.py); a pickled `checkpoint.pt` of format 1 is refused unread.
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
from langbench.learn import checkpoint
from langbench.learn.policy import PolicySpec
from langbench.learn.schedule import Hyperparameters

RUN_FORMAT = 2  # 2: checkpoint.safetensors (1 was a pickled checkpoint.pt)
CONFIG, VOCABULARY, CHECKPOINT, METRICS = "config.json", "vocabulary.json", "checkpoint.safetensors", "metrics.csv"
LLARP_KIND = "llarp"  # config.json's `policy` of a LLaRP run
PICKLED_CHECKPOINT = "checkpoint.pt"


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
    ppo: Mapping[str, Any] | None = None  # learn/ppo.py's PPOSettings, for a PPO run

    def __post_init__(self) -> None:
        if self.seed < 0 or self.episodes < 0:
            raise ValueError(f"seed {self.seed} and episodes {self.episodes} must be at least 0")

    def identity(self) -> dict[str, Any]:
        return {"algo": self.algo, "seed": self.seed, "data": self.data, "episodes": self.episodes,
                "policy": self.policy.to_json(), "init": self.init, "training": self.training.identity(),
                **({"ppo": dict(self.ppo)} if self.ppo is not None else {})}

    def to_json(self) -> dict[str, Any]:
        return {**self.identity(), "training": self.training.to_json(), "action_names": list(self.action_names),
                "version": self.version, "format": self.format}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> "RunConfig":
        return cls(data["algo"], int(data["seed"]), data["data"], int(data["episodes"]), PolicySpec.from_json(data["policy"]),
                   tuple(data["action_names"]), data.get("init"), training=Hyperparameters(**data["training"]), version=data["version"],
                   format=int(data["format"]), ppo=data.get("ppo"))


def is_llarp_run(path: Path) -> bool:
    """Whether `path` holds a LLaRP run (learn/llarp_run.py; its config.json says so), read without importing it."""
    try:
        return json.loads((path / CONFIG).read_text(encoding="utf-8")).get("policy") == LLARP_KIND
    except (OSError, ValueError, AttributeError):
        return False


def assemble(path: Path, files: Mapping[str, bytes]) -> None:
    """A new run directory's files written in a hidden sibling that is then renamed to `path`: RUN is absent or complete."""
    staging = path.with_name(f".{path.name}.staging")
    shutil.rmtree(staging, ignore_errors=True)
    staging.mkdir(parents=True)
    for name, data in files.items():
        (staging / name).write_bytes(data)
    if path.exists():
        path.rmdir()  # only ever an empty directory here (the caller checked)
    os.replace(staging, path)


class Run:
    """An open run directory."""

    def __init__(self, path: Path, config: RunConfig, vocabulary: Vocabulary) -> None:
        self.path, self.config, self.vocabulary = path, config, vocabulary

    @classmethod
    def create(cls, path: Path, config: RunConfig, vocabulary: Vocabulary, state: Mapping[str, Any], header: Sequence[str]) -> "Run":
        """Write a complete run (config, vocabulary, step-0 checkpoint, empty metrics) next to `path`, then rename it in."""
        assemble(path, {CONFIG: (json.dumps(config.to_json(), indent=2) + "\n").encode("utf-8"),
                        VOCABULARY: (json.dumps(vocabulary.to_json()) + "\n").encode("utf-8"),
                        CHECKPOINT: checkpoint.encode(state), METRICS: (",".join(header) + "\n").encode("utf-8")})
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
        if (path / PICKLED_CHECKPOINT).exists() and not (path / CHECKPOINT).exists():
            raise LangbenchError(f"{PICKLED_CHECKPOINT} is a pickle, which could run code as it loads, and is not read: train it again "
                                 f"(runs now keep {CHECKPOINT})", path / PICKLED_CHECKPOINT)
        if config.format != RUN_FORMAT or config.version != __version__:
            raise LangbenchError(f"checkpoint written by langbench {config.version} (run format {config.format}); this is langbench "
                                 f"{__version__} (run format {RUN_FORMAT}): train it again", path / CONFIG)
        if action_names is not None and tuple(action_names) != config.action_names:
            raise LangbenchError(f"checkpoint trained for another action space ({len(config.action_names)} skills, not these "
                                 f"{len(action_names)}{_first_difference(config.action_names, tuple(action_names))})", path / CONFIG)
        return cls(path, config, vocabulary)

    def checkpoint(self) -> dict[str, Any]:
        """The last checkpoint's state (tensors and JSON values only: reading it runs no code), its fields checked."""
        state = checkpoint.read(self.path / CHECKPOINT)
        policy, done = state.get("policy"), state.get("done")
        if not isinstance(policy, dict) or not all(isinstance(value, torch.Tensor) for value in policy.values()):
            raise LangbenchError("the checkpoint holds no policy (a table of tensors under 'policy')", self.path / CHECKPOINT)
        if type(done) is not int or done < 0 or not isinstance(state.get("algo"), str) or not isinstance(state.get("optimizer"), (dict, type(None))):
            raise LangbenchError("the checkpoint's algo, done or optimizer is not one train writes", self.path / CHECKPOINT)
        return state

    def save_checkpoint(self, state: Mapping[str, Any]) -> None:
        checkpoint.write(self.path / CHECKPOINT, state)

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
