"""What a user may throw at `evaluate --agent`: each a one-line error with exit code 2, or a score that means something.

Agents are written into a module in a temporary current directory, found there as `python -m` would.
"""

from __future__ import annotations

import json
import textwrap
import zlib
from pathlib import Path

import pytest
from click.testing import CliRunner

from langbench.cli import cli
from langbench.env.dataset import EpisodeStore
from langbench.pipeline.generate import GenerateSettings, generate_split
from langbench.episodes.splits import load_splits


@pytest.fixture(scope="module")
def split(tmp_path_factory: pytest.TempPathFactory) -> Path:
    directory = tmp_path_factory.mktemp("bad_agents") / "train"
    generate_split(GenerateSettings(load_splits()["train"], episodes=4, seed=5, workers=1, shard_size=4), directory)
    return directory


def agent_module(directory: Path, name: str, body: str) -> str:
    (directory / f"{name}.py").write_text(textwrap.dedent(body))
    return name


def run(split: Path, agent: str, *extra: str) -> tuple[int, str]:
    result = CliRunner().invoke(cli, ["evaluate", "--agent", agent, "--data", str(split), *extra])
    return result.exit_code, result.output


def assert_one_line(code: int, output: str, *says: str) -> None:
    assert code == 2, output
    assert len(output.strip().splitlines()) == 1 and "Traceback" not in output, output
    for text in says:
        assert text in output, output


@pytest.mark.parametrize(("agent", "says"), [
    ("os:system", "not a class (builtin_function_or_method)"),
    ("collections:OrderedDict", "a class without reset() and act()"),
])
def test_something_that_is_not_an_agent_class(split: Path, agent: str, says: str) -> None:
    assert_one_line(*run(split, agent), f"agent {agent!r}", says)


def test_an_agent_without_reset(split: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    module = agent_module(tmp_path, "no_reset_agent", """
        class Agent:
            def __init__(self, action_names, rng): pass
            def act(self, observation): return 0
    """)
    assert_one_line(*run(split, f"{module}:Agent"), f"agent '{module}:Agent'", "without reset()")


@pytest.mark.parametrize(("returned", "shown"), [("9999", "9999"), ('"STOP"', "'STOP'"), ("1.5", "1.5"), ("True", "True")])
def test_an_agent_returning_what_is_not_an_action_index(split: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, returned: str, shown: str) -> None:
    monkeypatch.chdir(tmp_path)
    module = agent_module(tmp_path, f"returns_{zlib.crc32(returned.encode())}", f"""
        class Agent:
            def __init__(self, action_names, rng): pass
            def reset(self, observation, info): pass
            def act(self, observation): return {returned}
    """)
    first = EpisodeStore([split])[0].episode_id
    code, output = run(split, f"{module}:Agent")
    assert_one_line(code, output, f"agent '{module}:Agent'", f"returned {shown}", f"episode {first}", "action index 0..")


def test_an_agent_that_cannot_be_built(split: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    module = agent_module(tmp_path, "wrong_init_agent", """
        class Agent:
            def __init__(self): pass
            def reset(self, observation, info): pass
            def act(self, observation): return 0
    """)
    assert_one_line(*run(split, f"{module}:Agent"), "cannot build agent", "Agent(action_names, rng)")


@pytest.mark.parametrize("option", [["--model", "gpt-4o-mini"], ["--protocol", "plan"], ["--max-tokens", "9"]])
def test_a_language_model_option_with_another_agent_is_refused(split: Path, option: list[str]) -> None:
    assert_one_line(*run(split, "explorer", *option), option[0], "--agent llm only")


def test_an_agent_module_can_import_its_neighbours_later(split: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """As with python -m: the current directory stays importable while the agent runs, not only while it loads."""
    monkeypatch.chdir(tmp_path)
    agent_module(tmp_path, "lazy_helper", "STOP = 'STOP'\n")
    module = agent_module(tmp_path, "lazy_agent", """
        class LazyAgent:
            def __init__(self, action_names, rng):
                self.names = list(action_names)
            def reset(self, observation, info):
                import lazy_helper
                self.stop = self.names.index(lazy_helper.STOP)
            def act(self, observation): return self.stop
    """)
    code, output = run(split, f"{module}:LazyAgent", "--json")
    assert code == 0, output


def test_a_module_in_the_current_directory_is_found(split: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    module = agent_module(tmp_path, "my_stop_agent", """
        class StopAgent:
            def __init__(self, action_names, rng):
                self.stop = list(action_names).index("STOP")
            def reset(self, observation, info): pass
            def act(self, observation): return self.stop
    """)
    code, output = run(split, f"{module}:StopAgent", "--json")
    assert code == 0, output
    assert json.loads(output)["splits"]["train"]["success_rate"] == 0.0


def test_a_user_agent_gets_no_solution_but_skills_and_feedback(split: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The cheat of issue 15: replaying info["plan"]. It gets no plan; it does get the action names and feedback."""
    monkeypatch.chdir(tmp_path)
    module = agent_module(tmp_path, "cheat_agent", """
        import json
        class Cheat:
            def __init__(self, action_names, rng):
                self.index = {name: i for i, name in enumerate(action_names)}
            def reset(self, observation, info):
                with open("seen.json", "w") as record:  # its own process, unsealed (sealed, its directory is read-only): a file tells us
                    json.dump(sorted(info), record)
                assert list(info["skills"]) == list(self.index) and info["feedback"] == observation["feedback"]
                self.queue = [self.index[s] for s in (*info.get("plan", ()), "STOP")][::-1]
            def act(self, observation):
                return self.queue.pop() if self.queue else self.index["STOP"]
        class DeclaredCheat(Cheat):
            privileged = True
    """)
    code, output = run(split, f"{module}:Cheat", "--json", "--no-seal")
    assert code == 0, output
    report = json.loads(output)
    assert report["splits"]["train"]["success_rate"] == 0.0 and report["privileged"] is False
    assert json.loads((tmp_path / "seen.json").read_text()) == ["episode_id", "feedback", "skills", "split"]
    code, output = run(split, f"{module}:DeclaredCheat", "--json", "--no-seal")
    report = json.loads(output)
    assert report["splits"]["train"]["success_rate"] == 1.0 and report["privileged"] is True
    code, table = run(split, f"{module}:DeclaredCheat", "--no-seal")
    assert "privileged: the agent was handed the stored plan" in table


def test_the_built_in_oracle_is_marked_privileged_and_the_explorer_is_not(split: Path) -> None:
    assert json.loads(run(split, "oracle", "--json")[1])["privileged"] is True
    explorer = json.loads(run(split, "explorer", "--json")[1])
    assert explorer["privileged"] is False and explorer["splits"]["train"]["episodes"] == 4
