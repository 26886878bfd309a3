"""What the language-model tests share: the scripted server's plans and evaluate through the CLI."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from click.testing import CliRunner

from langbench.cli import cli
from langbench.runs.llm.loopback import ChatServer
from langbench.episodes import Episode

KEY = "sk-test-4f1c9a77e2d0secret"


def stored_plans(episodes: list[Episode]) -> dict[str, list[str]]:
    plans = {episode.instruction: episode.plan for episode in episodes}
    assert len(plans) == len(episodes), "the scripted server keys episodes by instruction"
    return plans


def evaluate(server: ChatServer, data: Path, *extra: str, env: dict[str, str] | None = None) -> Any:
    args = ["evaluate", "--agent", "llm", "--model", "scripted", "--base-url", server.url, "--data", str(data), "--retry-delay", "0.01", *extra]
    return CliRunner(env=env).invoke(cli, args)


def report_of(result: Any, exit_code: int = 0) -> dict[str, Any]:
    assert result.exit_code == exit_code, result.output
    return json.loads(result.stdout)


def trajectories(log: Path) -> list[dict[str, Any]]:
    return [json.loads(line) for line in (log / "trajectories.jsonl").read_text().splitlines()]
