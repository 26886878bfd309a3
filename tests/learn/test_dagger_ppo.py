"""DAgger's expert is the planner from the current state; DAgger aggregates the learner's own episodes; PPO trains and resumes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from langbench.env import LanguageRearrangementEnv
from langbench.runs.loop import evaluate_dataset
from langbench.episodes.symbolic import type_members
from langbench.errors import LangbenchError
from langbench.learn.agent import learned_agent_factory, load_policy
from langbench.learn.expert import PlannerExpert
from langbench.learn.train import Algo, TrainSettings, train
from langbench.planning.solve import solve


def test_the_expert_reaches_the_goal_in_the_planners_optimal_length_from_random_mid_episode_states(learn_root: Path) -> None:
    env = LanguageRearrangementEnv(learn_root / "train", privileged=True)
    expert = PlannerExpert(env)
    rng = np.random.default_rng(4)
    checked = detours = 0
    for episode in range(40):
        observation, info = env.reset(options={"episode_index": episode})
        assert len(expert.plan() or ()) == len(info["plan"])  # from the start: as long as the stored optimal plan
        wander = int(rng.integers(1, 6))
        ended = False
        for _ in range(wander):
            _, _, terminated, truncated, _ = env.step(int(rng.integers(len(env.action_names) - 1)))  # anything but STOP
            ended = terminated or truncated
            if ended:
                break
        if ended:
            continue
        compiled, facts = env.compiled, env.facts()
        optimal = solve(compiled.goal, facts, compiled.symbols, type_members(compiled.episode, env.catalogue))
        steps = 0
        while True:
            skill = expert.next_skill()
            assert skill is not None
            _, _, terminated, _, step = env.step(env.action_names.index(skill))
            steps += 1
            assert not step["invalid"]
            if terminated:
                break
        assert step["success"] and steps == len(optimal.skills), (episode, steps, optimal.skills)
        checked += 1
        detours += steps != len(info["plan"])
    assert checked >= 20 and detours > 0  # some wandering changed what the optimal rest is


def test_dagger_aggregates_the_states_the_learner_reaches(learn_root: Path, replay_cache: Path, tmp_path: Path) -> None:
    out = tmp_path / "dagger"
    result = train(TrainSettings(Algo.DAGGER, learn_root, out, seed=0, episodes=100, epochs=3, steps=300, cache=replay_cache))
    rows = result.metrics
    assert [row["round"] for row in rows] == ["0", "1", "2"]
    assert int(rows[0]["labelled"]) == 0 and all(int(row["labelled"]) >= 300 for row in rows[1:])
    assert int(rows[2]["samples"]) == int(rows[0]["samples"]) + int(rows[1]["labelled"]) + int(rows[2]["labelled"])
    assert evaluate_dataset(learn_root, learned_agent_factory(out), max_episodes=20).splits["train"].episodes == 20


def test_ppo_trains_and_resumes_and_its_bag_policy_cannot_start_from_an_episode_policy(learn_root: Path, replay_cache: Path, bc_run: Path,
                                                                                      tmp_path: Path) -> None:
    out = tmp_path / "ppo"
    first = train(TrainSettings(Algo.PPO, learn_root, out, seed=0, steps=512, cache=replay_cache, envs=8))
    assert [int(row["timesteps"]) for row in first.metrics] == [512]
    second = train(TrainSettings(Algo.PPO, learn_root, out, seed=0, steps=1024, cache=replay_cache))  # the run's 8 envs
    assert second.resumed and [int(row["timesteps"]) for row in second.metrics] == [512, 1024]
    assert int(second.metrics[-1]["episodes"]) > 0
    assert load_policy(out).run.config.policy.architecture == "bag"
    assert evaluate_dataset(learn_root, learned_agent_factory(out), max_episodes=5).splits["train"].episodes == 5
    with pytest.raises(LangbenchError, match="this run's policy is recurrent, and ppo trains --policy bag"):
        train(TrainSettings(Algo.PPO, learn_root, tmp_path / "from_bc", seed=0, steps=64, init=bc_run, cache=replay_cache, policy="bag"))
    with pytest.raises(LangbenchError, match="this run's policy is bag, and bc trains the episode policy"):
        train(TrainSettings(Algo.BC, learn_root, tmp_path / "bc_from_ppo", seed=0, epochs=1, init=out, cache=replay_cache))
    assert not (tmp_path / "from_bc").exists() and not (tmp_path / "bc_from_ppo").exists()
