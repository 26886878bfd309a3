"""Baseline agents: the oracle always succeeds, the explorer acts validly from what it sees, agents load by name."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from langbench.env import LanguageRearrangementEnv
from langbench.runs.agents import ExplorerAgent, OracleAgent, RandomAgent, agent_factory
from langbench.runs.explorer import is_modal_can
from langbench.episodes import Episode
from langbench.errors import LangbenchError
from tests.playing import play


@pytest.mark.parametrize("harder", [False, True])
def test_oracle_succeeds_everywhere(env_split: Path, env_episodes: list[Episode], harder: bool) -> None:
    env = LanguageRearrangementEnv(env_split, harder=harder, privileged=True)
    agent = OracleAgent(env.action_names, np.random.default_rng(0))
    for index, episode in enumerate(env_episodes):
        success, infos = play(env, agent, index)
        assert success and len(infos) == len(episode.plan) + harder


@pytest.mark.parametrize("harder", [False, True])
def test_explorer_acts_validly_and_solves_named_moves(env_split: Path, env_episodes: list[Episode], harder: bool) -> None:
    env = LanguageRearrangementEnv(env_split, harder=harder)
    agent = ExplorerAgent(env.action_names, np.random.default_rng(0))
    for index, episode in enumerate(env_episodes):
        success, infos = play(env, agent, index)
        assert not any(info["invalid"] for info in infos), episode.episode_id
        if episode.family == "move_named_source":
            assert success, f"{episode.episode_id}: {episode.instruction}"


def test_explorer_ignores_the_privileged_plan(env_split: Path) -> None:
    env = LanguageRearrangementEnv(env_split, privileged=True)
    agent = ExplorerAgent(env.action_names, np.random.default_rng(0))
    observation, info = env.reset(options={"episode_index": 0})
    agent.reset(observation, {})
    with_plan = ExplorerAgent(env.action_names, np.random.default_rng(0))
    with_plan.reset(observation, info)
    assert agent.act(observation) == with_plan.act(observation)


def test_random_agent_is_reproducible(env_split: Path) -> None:
    env = LanguageRearrangementEnv(env_split)
    runs = [play(env, RandomAgent(env.action_names, np.random.default_rng(5)), 0)[1] for _ in range(2)]
    assert runs[0] == runs[1]


def test_agents_load_by_name_or_module_path() -> None:
    assert agent_factory("oracle") is OracleAgent
    assert agent_factory("langbench.runs.agents:RandomAgent") is RandomAgent
    for bad in ("nope", "langbench.runs.agents:Nope", "no_such_module:Agent"):
        with pytest.raises(LangbenchError):
            agent_factory(bad)


def test_the_readme_agent_example_runs(env_split: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The 10-line example of the README's agent interface, run as written through evaluate."""
    import json
    import re

    from click.testing import CliRunner

    from langbench.cli import cli

    readme = (Path(__file__).parents[2] / "README.md").read_text()
    example = re.search(r"### Agents.*?```python\n(.*?)```", readme, re.DOTALL).group(1)  # type: ignore[union-attr]
    assert len(example.strip().splitlines()) <= 12
    (tmp_path / "readme_agent.py").write_text(example)
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(cli, ["evaluate", "--agent", "readme_agent:GoToSofa", "--data", str(env_split), "--json"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    assert json.loads(result.output)["splits"]["train"]["episodes"] == 10


@pytest.mark.parametrize(("instruction", "verbs"), [
    ("gather every sponge you can find on the sofa.", [True]),
    ("i can see a mug on the sink, but the apple goes on the sofa.", [True]),
    ("put the pear on the sofa. the can on the sink can stay where it is.", [False, True]),
    ("bring a can and a mug to the sink.", [False]),
])
def test_the_explorer_reads_the_verb_can_apart_from_the_category(instruction: str, verbs: list[bool]) -> None:
    cans = [m.start() for m in re.finditer(r"\bcan\b", instruction)]
    assert [is_modal_can(instruction, at, at + 3) for at in cans] == verbs
