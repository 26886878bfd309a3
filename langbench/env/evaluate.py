"""Run an agent over every episode of each split and report the paper's metrics.

Success rate per split; efficiency 1 - n/max_steps averaged over episodes (n = max_steps on
failure, so a failed episode scores 0); the Paraphrastic Robustness and Behavior Generalization
aggregates are the unweighted means over the member splits present (paper, Table 1).
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from langbench.env.agents import AgentFactory
from langbench.env.env import LanguageRearrangementEnv
from langbench.export.reader import exported_splits
from langbench.planning.solve import MAX_STEPS
from langbench.validate.layout import split_directories
from langbench.world import Catalogue, load_catalogue

AGGREGATES: dict[str, tuple[str, ...]] = {
    "paraphrastic_robustness": ("rephrasing", "referring_expressions", "spatial_relationships", "context", "irrelevant_text"),
    "behavior_generalization": ("multiple_rearrangements", "novel_objects", "multiple_objects", "conditional_instructions"),
}
SEPARATE = ("train", "new_scenes")
TITLES = {"paraphrastic_robustness": "Paraphrastic Robustness", "behavior_generalization": "Behavior Generalization"}


@dataclass
class SplitResult:
    episodes: int = 0
    successes: int = 0
    efficiency_total: float = 0.0

    @property
    def success_rate(self) -> float:
        return self.successes / self.episodes if self.episodes else 0.0

    @property
    def efficiency(self) -> float:
        return self.efficiency_total / self.episodes if self.episodes else 0.0

    def to_json(self) -> dict[str, Any]:
        return {"success_rate": round(self.success_rate, 4), "efficiency": round(self.efficiency, 4), "episodes": self.episodes}


@dataclass
class Evaluation:
    splits: dict[str, SplitResult] = field(default_factory=dict)

    def aggregate(self, name: str) -> dict[str, Any] | None:
        """Mean success and efficiency over the member splits present; None when none is."""
        members = [split for split in AGGREGATES[name] if split in self.splits]
        if not members:
            return None
        return {
            "success_rate": round(float(np.mean([self.splits[s].success_rate for s in members])), 4),
            "efficiency": round(float(np.mean([self.splits[s].efficiency for s in members])), 4),
            "splits": members,
        }

    def to_json(self) -> dict[str, Any]:
        return {
            "splits": {name: result.to_json() for name, result in self.splits.items()},
            "aggregate": {name: self.aggregate(name) for name in AGGREGATES},
        }

    def table(self) -> str:
        """Train and New Scenes, then each aggregate over its splits, then any other split."""
        rows = [f"{'dataset':<30}{'success':>9}{'efficiency':>12}{'episodes':>10}"]

        def row(label: str, success: float, efficiency: float, episodes: str) -> None:
            rows.append(f"{label:<30}{100 * success:>8.1f}%{efficiency:>12.3f}{episodes:>10}")

        for name in SEPARATE:
            if name in self.splits:
                result = self.splits[name]
                row(name, result.success_rate, result.efficiency, str(result.episodes))
        for name, members in AGGREGATES.items():
            summary = self.aggregate(name)
            if summary is None:
                continue
            row(TITLES[name], summary["success_rate"], summary["efficiency"], f"{len(summary['splits'])}/{len(members)} sets")
            for split in summary["splits"]:
                result = self.splits[split]
                row(f"  {split}", result.success_rate, result.efficiency, str(result.episodes))
        grouped = set(SEPARATE).union(*AGGREGATES.values())
        for name, result in self.splits.items():
            if name not in grouped:
                row(name, result.success_rate, result.efficiency, str(result.episodes))
        return "\n".join(rows)


def run_split(env: LanguageRearrangementEnv, factory: AgentFactory, rng: np.random.Generator) -> SplitResult:
    """Every episode of the env once, in order; the agent is built once and reset per episode."""
    agent = factory(env.action_names, rng)
    result = SplitResult()
    for index in range(len(env.episodes)):
        observation, info = env.reset(seed=int(rng.integers(2**31)), options={"episode_index": index})
        agent.reset(observation, info)
        success, steps = False, MAX_STEPS
        for _ in range(MAX_STEPS):
            observation, _, terminated, truncated, step_info = env.step(agent.act(observation))
            if terminated or truncated:
                success, steps = step_info["success"], step_info["steps"]
                break
        result.episodes += 1
        if success:
            result.successes += 1
            result.efficiency_total += 1.0 - steps / MAX_STEPS
    return result


def evaluate_dataset(data: Path, factory: AgentFactory, harder: bool = False, seed: int = 0, catalogue: Catalogue | None = None) -> Evaluation:
    """Evaluate on a dataset root (each split subdirectory) or on one split directory."""
    catalogue = catalogue or load_catalogue()
    evaluation = Evaluation()
    for name, directory in (exported_splits(data) or split_directories(data)).items():
        env = LanguageRearrangementEnv(directory, harder=harder, catalogue=catalogue)
        rng = np.random.default_rng([seed, zlib.crc32(name.encode())])
        evaluation.splits[name] = run_split(env, factory, rng)
        env.close()
    return evaluation
