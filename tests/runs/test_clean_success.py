"""Clean success (issue 34): a success that moved nothing the goal does not name, beside the paper's success."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from langbench.domain import parse_skill
from langbench.runs.agents import OracleAgent
from langbench.runs.loop import evaluate_dataset
from langbench.runs.explorer import ExplorerAgent
from langbench.runs.probes import SweepProbe
from langbench.episodes.splits import load_splits
from langbench.pipeline.generate import GenerateSettings, generate_split

SPLITS = ("train", "referring_expressions", "conditional_instructions", "multiple_objects", "multiple_rearrangements", "rephrasing")


@pytest.fixture(scope="module")
def root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("clean")
    specs = load_splits()
    for name in SPLITS:
        generate_split(GenerateSettings(specs[name], episodes=8, seed=21, workers=1, shard_size=8), root / name)
    return root


class ExtraMoveOracle(OracleAgent):
    """The oracle, after first carrying one object neither plan nor goal names between two surfaces the plan never visits."""

    moved: list[bool] = []  # per episode, in order: whether the extra move was made

    def __init__(self, action_names: Sequence[str], rng: np.random.Generator) -> None:
        super().__init__(action_names, rng)
        self.categories = [parse_skill(n)[1] for n in action_names if n.startswith("pick(")]
        containers = {parse_skill(n)[1] for n in action_names if n.startswith("open(")}
        self.surfaces = [parse_skill(n)[1] for n in action_names if n.startswith("nav(") and parse_skill(n)[1] not in containers]

    def reset(self, observation: dict[str, Any], info: dict[str, Any]) -> None:
        super().reset(observation, info)
        self.used = {argument for skill in info["plan"] for argument in parse_skill(skill)[1:]}
        self.used |= {c for c in self.categories if c in str(info["goal"])}  # e.g. the other branch's object must stay
        self.spare = [name for name in self.surfaces if name not in self.used]
        self.detour = ["look"] if len(self.spare) >= 2 else []
        ExtraMoveOracle.moved.append(False)

    def act(self, observation: dict[str, Any]) -> int:
        if not self.detour:
            return super().act(observation)
        step = self.detour.pop(0)
        if step == "look":  # walk to a spare surface, then pick what lies there, or try the next one
            self.detour = ["pick"]
            return self.index[f"nav({self.spare[0]})"]
        if step == "pick":
            seen = [c for c, shown in zip(self.categories, observation["visible"]) if shown and c not in self.used]
            if seen:
                self.detour = [f"nav({self.spare[1]})", f"place({self.spare[1]})"]
                return self.index[f"pick({seen[0]})"]
            self.spare.pop(0)
            self.detour = ["look"] if len(self.spare) >= 2 else []
            return self.act(observation)
        if step.startswith("place("):
            ExtraMoveOracle.moved[-1] = True
        return self.index[step]


@pytest.mark.parametrize("harder", [False, True], ids=["standard", "harder"])
def test_clean_success_is_never_above_success(root: Path, harder: bool) -> None:
    for agent in (ExplorerAgent, SweepProbe, OracleAgent):
        evaluation = evaluate_dataset(root, agent, harder=harder)
        for name, result in evaluation.splits.items():
            assert all(o.success or not o.clean_success for o in result.outcomes)
            assert result.clean_success_rate <= result.success_rate
        report = evaluation.to_json()
        assert all(s["clean_success_rate"] <= s["success_rate"] for s in report["aggregate"].values() if s)


def test_the_oracle_succeeds_cleanly_on_every_episode(root: Path) -> None:
    for harder in (False, True):
        for name, result in evaluate_dataset(root, OracleAgent, harder=harder).splits.items():
            assert [o.clean_success for o in result.outcomes] == [o.success for o in result.outcomes] == [True] * 8, name


def test_moving_one_extra_object_keeps_success_and_loses_clean_success(root: Path) -> None:
    ExtraMoveOracle.moved.clear()
    evaluation = evaluate_dataset(root, ExtraMoveOracle)
    outcomes = [o for name in evaluation.splits for o in evaluation.splits[name].outcomes]
    assert len(outcomes) == len(ExtraMoveOracle.moved) and sum(ExtraMoveOracle.moved) >= len(outcomes) // 2
    for outcome, moved in zip(outcomes, ExtraMoveOracle.moved):
        assert outcome.success, outcome.episode_id
        assert outcome.clean_success is not moved, outcome.episode_id
    assert sum(r.clean_success_rate for r in evaluation.splits.values()) < sum(r.success_rate for r in evaluation.splits.values())
