"""PPO for the episode policy: an update recomputes the very distribution the rollout drew from, from each copy's stored state; a
resumed trainer is the uninterrupted one and the same seed gives the same losses; it starts from a BC run and plays as a learned agent."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch
from click.testing import CliRunner

from langbench.cli import cli
from langbench.env.wrappers import Vocabulary, observer_lexicon
from langbench.errors import LangbenchError
from langbench.learn import ppo
from langbench.learn.agent import build_policy, learned_agent_factory, load_policy, observation_encoder
from langbench.learn.policy import PolicySpec
from langbench.learn.ppo_episode import EpisodeTrainer
from langbench.learn.rundir import Run
from langbench.learn.train import Algo, TrainSettings, first_episodes, train
from langbench.runs.loop import evaluate_dataset
from langbench.world import load_catalogue
from tests.one_line import assert_one_line_error


def _trainer(root: Path, seed: int = 0, envs: int = 6) -> EpisodeTrainer:
    catalogue = load_catalogue()
    episodes = first_episodes(root / "train", 60)
    spec = PolicySpec(architecture="recurrent", memory=True, mentions=True, text_encoder="bag")
    encoder = observation_encoder(spec, Vocabulary.build((e.instruction for e in episodes), observer_lexicon(catalogue)), catalogue)
    settings = ppo.PPOSettings(envs=envs, rollout=24, batch_size=48)
    torch.manual_seed(0)
    return EpisodeTrainer(ppo.vector_env(episodes, settings, encoder, catalogue), build_policy(spec, encoder, catalogue), settings, seed)


def _recomputed(trainer: EpisodeTrainer, rollout: dict) -> tuple[torch.Tensor, torch.Tensor]:
    """The log-probabilities of the taken skills and the values, [rollout, copies], as an update computes them."""
    observations = {key: torch.from_numpy(np.swapaxes(value, 0, 1).copy()) for key, value in rollout["observations"].items()}
    state = dict(rollout["state"])
    state["instruction"] = trainer.policy.encode_instruction(observations["instruction"][:, 0])
    with torch.no_grad():
        logits, values, _ = trainer.policy.sequence(observations, state, torch.from_numpy(rollout["starts"].T.copy()),
                                                    torch.from_numpy(np.swapaxes(rollout["masks"], 0, 1).copy()))
    logp = torch.log_softmax(logits, dim=2).gather(2, rollout["actions"].T[..., None])[..., 0]
    return logp.T, values.T


def test_an_update_recomputes_the_rollouts_distribution_across_episode_ends_and_rollout_boundaries(learn_root: Path) -> None:
    trainer = _trainer(learn_root)
    trainer._rollout()  # the second rollout starts mid-episode: its rows begin from the state acting left
    rollout, successes, _ = trainer._rollout()
    starts = rollout["starts"]
    assert not starts[0].all() and starts[1:].any()  # carried-over rows, and episodes that began inside the rollout
    logp, values = _recomputed(trainer, rollout)
    assert torch.allclose(logp, rollout["log_probs"], atol=1e-5) and torch.allclose(values, rollout["returns"] - rollout["advantages"], atol=1e-5)
    assert np.take_along_axis(rollout["masks"], rollout["actions"].numpy()[..., None], axis=2).all()  # only unmasked skills drawn
    assert (rollout["masks"].sum(2) < rollout["masks"].shape[2]).any()


def test_a_trainer_restored_from_its_resume_state_continues_as_the_uninterrupted_one(learn_root: Path) -> None:
    whole = _trainer(learn_root)
    losses = [whole.iterate()[0] for _ in range(2)]
    first = _trainer(learn_root)
    assert first.iterate()[0] == losses[0]
    saved = {"policy": {k: v.clone() for k, v in first.policy.state_dict().items()}, "optimizer": first.optimizer.state_dict(),
             "resume": first.resume_state()}
    again = _trainer(learn_root)
    again.policy.load_state_dict(saved["policy"])
    again.optimizer.load_state_dict(saved["optimizer"])
    again.restore(saved["resume"], first.timesteps)
    assert again.iterate()[0] == losses[1] and again.timesteps == whole.timesteps
    assert all(torch.equal(value, whole.policy.state_dict()[key]) for key, value in again.policy.state_dict().items())


def test_the_same_seed_gives_the_same_losses_and_another_seed_others(learn_root: Path) -> None:
    runs = [_trainer(learn_root, seed).iterate()[0] for seed in (1, 1, 2)]
    assert runs[0] == runs[1] and runs[0] != runs[2] and runs[0]["entropy"] > 0


def test_ppo_starts_from_a_bc_run_trains_the_episode_policy_and_plays_it(learn_root: Path, replay_cache: Path, bc_run: Path,
                                                                         tmp_path: Path) -> None:
    out = tmp_path / "ppo_from_bc"
    result = train(TrainSettings(Algo.PPO, learn_root, out, seed=0, steps=512, init=bc_run, cache=replay_cache, envs=8))
    assert [int(row["timesteps"]) for row in result.metrics] == [512]
    loaded, cloned = load_policy(out), load_policy(bc_run)
    assert loaded.run.config.policy == cloned.run.config.policy  # the BC run's episode policy, GRU, memory and pointer
    after, before = loaded.policy.state_dict(), cloned.policy.state_dict()
    assert set(after) == set(before) and any(not torch.equal(after[key], before[key]) for key in before)
    assert evaluate_dataset(learn_root, learned_agent_factory(out), max_episodes=5).splits["train"].episodes == 5
    resumed = train(TrainSettings(Algo.PPO, learn_root, out, seed=0, steps=1024, init=bc_run, cache=replay_cache))  # the same command
    assert resumed.resumed and [int(row["timesteps"]) for row in resumed.metrics] == [512, 1024]
    assert Run.open(out).checkpoint()["resume"]["starts"].dtype == torch.bool


def test_ppo_of_the_episode_policy_from_scratch_and_its_refusals(learn_root: Path, replay_cache: Path, bc_run: Path, tmp_path: Path,
                                                                monkeypatch: pytest.MonkeyPatch) -> None:
    scratch = tmp_path / "scratch"
    train(TrainSettings(Algo.PPO, learn_root, scratch, seed=0, steps=256, cache=replay_cache, envs=4, policy="feedforward", memory=False))
    spec = load_policy(scratch).run.config.policy
    assert (spec.architecture, spec.memory, spec.mentions) == ("feedforward", False, True)
    with pytest.raises(LangbenchError, match="this run's policy is recurrent, and ppo trains --policy feedforward"):
        train(TrainSettings(Algo.PPO, learn_root, tmp_path / "other", seed=0, steps=64, init=bc_run, cache=replay_cache, policy="feedforward"))
    assert_one_line_error(CliRunner().invoke(cli, ["train", "--algo", "ppo", "--data", str(learn_root), "--out", str(tmp_path / "bag"),
                                                   "--init", str(scratch), "--policy", "recurrent", "--steps", "64"]),
                          "this run's policy is feedforward, and ppo trains --policy recurrent")
    monkeypatch.setattr(torch.cuda, "is_available", lambda: True)  # a GPU torch sees: the episode policy still stays on the CPU
    with pytest.raises(LangbenchError, match="--device cuda: ppo trains the episode policy on the CPU"):
        train(TrainSettings(Algo.PPO, learn_root, tmp_path / "cuda", seed=0, steps=64, cache=replay_cache, policy="recurrent", device="cuda"))
    assert not (tmp_path / "other").exists() and not (tmp_path / "bag").exists() and not (tmp_path / "cuda").exists()
