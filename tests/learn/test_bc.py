"""Behaviour cloning learns, round-trips through its run directory, repeats with its seed and resumes."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import torch

from langbench.env import LanguageRearrangementEnv
from langbench.runs.agents import RandomAgent
from langbench.runs.loop import evaluate_dataset
from langbench.learn.agent import learned_agent_factory, load_policy
from langbench.learn.replay import replayed_steps
from langbench.learn.train import Algo, TrainSettings, train


def test_bc_beats_random_on_the_episodes_it_trained_on(learn_root: Path, bc_run: Path) -> None:
    learned = evaluate_dataset(learn_root, learned_agent_factory(bc_run), max_episodes=150).splits["train"].success_rate
    random = evaluate_dataset(learn_root, RandomAgent, max_episodes=150).splits["train"].success_rate
    assert learned >= random + 0.2 and learned >= 3 * random, (learned, random)


def test_the_checkpoint_round_trips_to_the_same_actions(learn_root: Path, bc_run: Path) -> None:
    first, second = load_policy(bc_run), load_policy(bc_run)
    for a, b in zip(first.policy.state_dict().values(), second.policy.state_dict().values()):
        assert torch.equal(a, b)
    env = LanguageRearrangementEnv(learn_root / "train")
    agents = [learned_agent_factory(bc_run)(env.action_names, np.random.default_rng(0)) for _ in range(2)]
    actions: list[list[int]] = [[], []]
    for episode in range(10):
        observation, info = env.reset(options={"episode_index": episode})
        for agent in agents:
            agent.reset(observation, info)
        for _ in range(8):
            chosen = [agent.act(observation) for agent in agents]
            for record, action in zip(actions, chosen):
                record.append(action)
            observation, _, terminated, truncated, _ = env.step(chosen[0])
            if terminated or truncated:
                break
    assert actions[0] == actions[1] and len(set(actions[0])) > 3


def test_the_replayed_steps_are_what_the_agent_perceives(learn_root: Path, replay_cache: Path) -> None:
    steps = replayed_steps(learn_root / "train", 20, replay_cache)
    assert set(np.unique(steps.episode)) == set(range(20))
    assert steps.mask[np.arange(len(steps)), steps.label].all()  # the expert's skill is never masked
    assert not any("plan" in text or "nav(" in text for text in steps.texts)


def _losses(run: Path) -> list[float]:
    return [float(row["loss"]) for row in load_policy(run).run.metrics()]


def test_the_same_seed_gives_the_same_losses(learn_root: Path, replay_cache: Path, tmp_path: Path) -> None:
    for name, seed in (("a", 3), ("b", 3), ("c", 4)):
        train(TrainSettings(Algo.BC, learn_root, tmp_path / name, seed=seed, episodes=100, epochs=2, cache=replay_cache))
    assert _losses(tmp_path / "a") == _losses(tmp_path / "b")
    assert _losses(tmp_path / "a") != _losses(tmp_path / "c")


def test_a_rerun_resumes_from_the_last_checkpoint(learn_root: Path, replay_cache: Path, tmp_path: Path) -> None:
    straight, resumed = tmp_path / "straight", tmp_path / "resumed"
    train(TrainSettings(Algo.BC, learn_root, straight, seed=1, episodes=100, epochs=3, cache=replay_cache))
    train(TrainSettings(Algo.BC, learn_root, resumed, seed=1, episodes=100, epochs=1, cache=replay_cache))
    result = train(TrainSettings(Algo.BC, learn_root, resumed, seed=1, episodes=100, epochs=3, cache=replay_cache))
    assert result.resumed
    assert [row["epoch"] for row in result.metrics] == ["1", "2", "3"]  # epochs 2 and 3 added, epoch 1 not redone
    assert _losses(straight) == _losses(resumed)
    for a, b in zip(load_policy(straight).policy.state_dict().values(), load_policy(resumed).policy.state_dict().values()):
        assert torch.equal(a, b)
    config = json.loads((resumed / "config.json").read_text())
    assert config["algo"] == "bc" and config["episodes"] == 100 and len(config["action_names"]) == 62
