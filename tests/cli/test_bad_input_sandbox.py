"""What a module:Class agent may do in its own process, and what evaluate answers: one line naming the agent, exit 2.

Each agent is a module written into a temporary current directory, found there as `python -m` would.
"""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

import pytest
from click.testing import CliRunner

from langbench.cli import cli
from langbench.pipeline.generate import GenerateSettings, generate_split
from langbench.episodes.splits import load_splits

STOP_AGENT = """
    class Agent:
        def __init__(self, action_names, rng):
            self.stop = list(action_names).index("STOP")
        def reset(self, observation, info): pass
        def act(self, observation):
            {act}
            return self.stop
"""


@pytest.fixture(scope="module")
def split(tmp_path_factory: pytest.TempPathFactory) -> Path:
    directory = tmp_path_factory.mktemp("sandboxed_agents") / "train"
    generate_split(GenerateSettings(load_splits()["train"], episodes=2, seed=5, workers=1, shard_size=2), directory)
    return directory


def evaluate(split: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, act: str, *extra: str,
             body: str = STOP_AGENT) -> tuple[int, str, str]:
    """Write the agent (its act() runs `act` first), evaluate it; (exit code, stdout, stderr)."""
    monkeypatch.chdir(tmp_path)
    name = f"agent_{abs(hash(act)) % 10**8}"
    (tmp_path / f"{name}.py").write_text(textwrap.dedent(body).replace("{act}", act))
    result = CliRunner().invoke(cli, ["evaluate", "--agent", f"{name}:Agent", "--data", str(split), *extra])
    return result.exit_code, result.stdout, result.stderr


def error_line(code: int, stdout: str, stderr: str, *says: str) -> str:
    assert code == 2, (stdout, stderr)
    assert "Traceback" not in stdout and stderr.strip().splitlines(), (stdout, stderr)
    last = stderr.strip().splitlines()[-1]
    for text in says:
        assert text in last, last
    return last


def test_an_agent_that_sleeps_is_stopped_at_the_step_timeout(split: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    code, stdout, stderr = evaluate(split, tmp_path, monkeypatch, "import time; time.sleep(60)", "--step-timeout", "0.5")
    error_line(code, stdout, stderr, ":Agent' did not answer within 0.5 s in act() at step 1 of episode", "--step-timeout")
    assert len(stderr.strip().splitlines()) == 1, stderr


def test_sys_exit_inside_act_is_an_agent_error(split: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    code, stdout, stderr = evaluate(split, tmp_path, monkeypatch, "import sys; sys.exit(0)", "--json")
    error_line(code, stdout, stderr, ":Agent' called sys.exit(0) in act() at step 1")
    assert stdout == ""


def test_an_agent_process_that_dies_is_one_line_with_its_exit_code(split: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    code, stdout, stderr = evaluate(split, tmp_path, monkeypatch, "import os; os._exit(7)")
    error_line(code, stdout, stderr, ":Agent': its process ended in act() at step 1", "exit code 7")


def test_the_agents_print_stays_out_of_json_stdout(split: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    code, stdout, _ = evaluate(split, tmp_path, monkeypatch, "print('thinking...'); import sys; sys.stdout.write('more\\n')", "--json")
    assert code == 0
    assert json.loads(stdout)["splits"]["train"]["episodes"] == 2


def test_an_agent_that_mutates_its_observation_and_info_cannot_crash_the_evaluator(split: Path, tmp_path: Path,
                                                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    body = """
        class Agent:
            def __init__(self, action_names, rng):
                self.stop = list(action_names).index("STOP")
            def reset(self, observation, info):
                info.clear(); observation.clear()
            def act(self, observation):
                observation["instruction"] = None; observation.pop("feedback", None)
                return self.stop
    """
    code, stdout, _ = evaluate(split, tmp_path, monkeypatch, "", "--json", body=body)
    assert code == 0, stdout
    assert json.loads(stdout)["splits"]["train"]["episodes"] == 2


def test_the_agents_own_exception_is_one_line_and_its_traceback_under_a_heading(split: Path, tmp_path: Path,
                                                                                monkeypatch: pytest.MonkeyPatch) -> None:
    code, stdout, stderr = evaluate(split, tmp_path, monkeypatch, "ratio = 1 / 0")
    last = error_line(code, stdout, stderr, ":Agent' raised ZeroDivisionError in act() at step 1 of episode", "division by zero")
    heading, *trace = stderr.strip().splitlines()[:-1]
    assert heading == "The agent's own traceback (its code, not langbench's):"
    text = "\n".join(trace)
    assert "Traceback" in text and "ratio = 1 / 0" in text and "agent_" in text
    assert "langbench" not in text.replace("not langbench", ""), text  # none of our frames
    assert last.startswith("Error: agent ")


def test_an_unknown_module_is_one_line(split: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(cli, ["evaluate", "--agent", "no_such_agent_module:Agent", "--data", str(split)])
    assert result.exit_code == 2 and "cannot load agent 'no_such_agent_module:Agent'" in result.output
    assert len(result.output.strip().splitlines()) == 1
