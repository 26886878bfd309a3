"""Runs for the report tests: the explorer, the oracle and a scripted language model over the small train split."""

from __future__ import annotations

from pathlib import Path

import pytest
from click.testing import CliRunner

from langbench.cli import cli
from langbench.env.dataset import load_episodes
from langbench.runs.llm.loopback import ChatServer, instruction_of


def evaluate(data: Path, log: Path, *args: str) -> Path:
    result = CliRunner().invoke(cli, ["evaluate", "--data", str(data), "--log-dir", str(log), *args], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return log


@pytest.fixture(scope="session")
def runs(small_train: Path, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """run name -> run directory: explorer, oracle, and an llm answering the stored plan for half the episodes."""
    root = tmp_path_factory.mktemp("runs")
    plans = {e.instruction: e.plan for i, e in enumerate(load_episodes(small_train)) if i % 2 == 0}
    made = {"explorer": evaluate(small_train, root / "explorer", "--agent", "explorer"),
            "oracle": evaluate(small_train, root / "oracle", "--agent", "oracle")}
    with ChatServer(lambda body: "\n".join([*plans.get(instruction_of(body), ["I do not know."]), "STOP"])) as server:
        made["llm"] = evaluate(small_train, root / "llm", "--agent", "llm", "--model", "scripted", "--base-url", server.url,
                               "--protocol", "plan", "--retry-delay", "0.01")
    return made
