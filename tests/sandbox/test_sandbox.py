"""A module:Class agent runs in its own process: the hostile agent that reads the evaluator's memory finds no plan there."""

from __future__ import annotations

from pathlib import Path

import pytest

from langbench.runs.agents import ExplorerAgent, agent_factory
from langbench.runs.loop import evaluate_dataset
from langbench.sandbox.process import SandboxedFactory
from tests.sandbox.hostile_agent import PlanThief

ROOT = Path(__file__).resolve().parents[2]
THIEF = "tests.sandbox.hostile_agent:PlanThief"


def scores(split: Path, factory: object) -> list[tuple[bool, int]]:
    result = evaluate_dataset(split, factory, agent_name="agent")  # type: ignore[arg-type]
    return [(o.success, o.steps) for o in result.splits["train"].outcomes]


def test_the_hostile_agent_steals_the_plan_in_process_and_nothing_in_its_own(env_split: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.syspath_prepend(str(ROOT))
    in_process = scores(env_split, PlanThief)
    assert all(success for success, _ in in_process)  # in our process the plan is there to take
    factory = agent_factory(THIEF)
    assert isinstance(factory, SandboxedFactory) and not factory.privileged
    try:
        sandboxed = scores(env_split, factory)
    finally:
        factory.close()
    explorer = scores(env_split, ExplorerAgent)
    assert sandboxed == explorer  # exactly what the agent scores without the plan
    assert sandboxed != in_process


def test_built_in_and_langbench_agents_stay_in_process() -> None:
    assert agent_factory("explorer") is ExplorerAgent
    assert agent_factory("langbench.runs.explorer:ExplorerAgent") is ExplorerAgent
