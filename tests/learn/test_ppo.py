"""PPO on the batched env: a killed and rerun run is the uninterrupted run, the same seed the same losses; its hyperparameters
live in config.json; the kept instruction encodings; its options."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch
from click.testing import CliRunner

from langbench.cli import cli
from langbench.env.wrappers import Vocabulary, observer_lexicon
from langbench.errors import LangbenchError
from langbench.learn import ppo
from langbench.learn.agent import build_policy, observation_encoder
from langbench.learn.policy import PolicySpec
from langbench.learn.rundir import Run
from langbench.learn.train import first_episodes
from langbench.world import load_catalogue
from langbench.learn.train import Algo, TrainSettings, train
from tests.one_line import assert_one_line_error

CHUNK = 8 * 64 * 16  # 8 envs, the default rollout and chunk


def _settings(root: Path, out: Path, cache: Path, steps: int) -> TrainSettings:
    return TrainSettings(Algo.PPO, root, out, seed=3, episodes=100, steps=steps, cache=cache, envs=8)


def _learned(rows: list[dict[str, str]]) -> list[dict[str, str]]:
    return [{key: value for key, value in row.items() if key not in ("seconds", "steps_per_second")} for row in rows]


def test_a_killed_and_rerun_run_is_the_uninterrupted_run(learn_root: Path, replay_cache: Path, tmp_path: Path,
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    whole = train(_settings(learn_root, tmp_path / "whole", replay_cache, 2 * CHUNK))
    chunks = [0]
    real = ppo.train_chunk

    def killed_in_the_second_chunk(trainer: ppo.Trainer, timesteps: int, on_steps: object = None, writer: object = None) -> dict[str, float]:
        chunks[0] += 1
        if chunks[0] == 2:
            real(trainer, timesteps // 2)  # half a chunk's rollouts, updates and draws happen, then the process dies
            raise KeyboardInterrupt
        return real(trainer, timesteps)

    monkeypatch.setattr(ppo, "train_chunk", killed_in_the_second_chunk)
    with pytest.raises(KeyboardInterrupt):
        train(_settings(learn_root, tmp_path / "killed", replay_cache, 2 * CHUNK))
    monkeypatch.setattr(ppo, "train_chunk", real)
    resumed = train(_settings(learn_root, tmp_path / "killed", replay_cache, 2 * CHUNK))
    assert resumed.resumed and len(resumed.metrics) == 2
    assert _learned(resumed.metrics) == _learned(whole.metrics)
    ours, theirs = Run.open(tmp_path / "killed").checkpoint(), Run.open(tmp_path / "whole").checkpoint()
    assert all(torch.equal(ours["policy"][key], theirs["policy"][key]) for key in theirs["policy"])
    assert int(whole.metrics[-1]["episodes"]) > 0


def test_every_hyperparameter_is_in_config_json_and_read_from_there(learn_root: Path, replay_cache: Path, tmp_path: Path,
                                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "ppo"
    built: list[ppo.PPOSettings] = []
    updates: list[tuple[int, int]] = []  # (minibatches, rows) of each update

    class Recording(ppo.Trainer):
        def __init__(self, env: object, policy: object, settings: ppo.PPOSettings, *args: object, **kwargs: object) -> None:
            super().__init__(env, policy, settings, *args, **kwargs)  # type: ignore[arg-type]
            built.append(settings)
            assert self.env.num_envs == settings.envs and self.masks.shape[0] == settings.rollout
            assert self.optimizer.param_groups[0]["lr"] == settings.learning_rate

        def _update(self, rollout: tuple[dict[str, torch.Tensor], np.ndarray]) -> dict[str, float]:
            steps = float(self.optimizer.state_dict()["state"].get(0, {}).get("step", 0.0))  # Adam's count of its steps
            losses = super()._update(rollout)
            updates.append((int(float(self.optimizer.state_dict()["state"][0]["step"]) - steps), len(rollout[0]["actions"].reshape(-1))))
            return losses

    monkeypatch.setattr(ppo, "Trainer", Recording)
    train(_settings(learn_root, out, replay_cache, 1024))
    train(TrainSettings(Algo.PPO, learn_root, out, seed=3, episodes=100, steps=2048, cache=replay_cache))  # resumed: no --envs
    recorded = json.loads((out / "config.json").read_text())["ppo"]
    assert recorded == {**ppo.PPOSettings().to_json(), "envs": 8}
    settings = ppo.PPOSettings.from_json(recorded)
    assert built == [settings] * 2
    assert updates == [(settings.epochs * -(-settings.per_rollout // settings.batch_size), settings.per_rollout)] * 4
    for bad in ({"batch_size": -4}, {"gamma": float("nan")}, {"envs": 10**9}, {"learning_rate": 5.0}, {"epochs": "four"}, {"momentum": 0.9}):
        with pytest.raises(LangbenchError, match="ppo"):
            ppo.PPOSettings.from_json({**recorded, **bad})


def test_a_rerun_with_other_envs_is_refused_and_without_envs_resumes_with_the_runs(learn_root: Path, replay_cache: Path, tmp_path: Path) -> None:
    out = tmp_path / "ppo"
    train(_settings(learn_root, out, replay_cache, 1024))
    with pytest.raises(LangbenchError, match=r"another ppo.envs \(8, not 16\)"):
        train(TrainSettings(Algo.PPO, learn_root, out, seed=3, episodes=100, steps=2048, cache=replay_cache, envs=16))
    again = train(TrainSettings(Algo.PPO, learn_root, out, seed=3, episodes=100, steps=2048, cache=replay_cache))
    assert again.resumed and [int(row["timesteps"]) for row in again.metrics] == [1024, 2048]


def test_tensorboard_logs_go_through_torchs_summary_writer(learn_root: Path, replay_cache: Path, tmp_path: Path) -> None:
    logs = tmp_path / "tb"
    train(TrainSettings(Algo.PPO, learn_root, tmp_path / "ppo", seed=0, episodes=50, steps=1024, cache=replay_cache, envs=8,
                        tensorboard=logs))
    assert list(logs.glob("ppo_*/events.out.tfevents.*"))


@pytest.mark.parametrize(("option", "value", "needle"), [("--envs", "0", "--envs"), ("--device", "tpu", "--device")])
def test_bad_ppo_options_exit_2_in_one_line(learn_root: Path, tmp_path: Path, option: str, value: str, needle: str) -> None:
    result = CliRunner().invoke(cli, ["train", "--algo", "ppo", "--data", str(learn_root), "--out", str(tmp_path / "run"), option, value])
    assert result.exit_code == 2 and needle in result.output and "Traceback" not in result.output


@pytest.mark.skipif(torch.cuda.is_available(), reason="this machine has a GPU: --device cuda is valid here")
def test_device_cuda_without_a_gpu_is_refused_before_anything_is_written(learn_root: Path, tmp_path: Path) -> None:
    out = tmp_path / "run"
    result = CliRunner().invoke(cli, ["train", "--algo", "ppo", "--data", str(learn_root), "--out", str(out), "--device", "cuda"],
                                catch_exceptions=False)
    assert_one_line_error(result, "--device cuda", "no GPU")
    assert not out.exists()


def test_the_same_seed_gives_the_same_losses_and_another_seed_others(learn_root: Path, replay_cache: Path, tmp_path: Path) -> None:
    runs = [train(TrainSettings(Algo.PPO, learn_root, tmp_path / name, seed=seed, episodes=100, steps=1024, cache=replay_cache, envs=8))
            for name, seed in (("a", 1), ("b", 1), ("c", 2))]
    first, again, other = (_learned(run.metrics) for run in runs)
    assert first == again and first != other
    assert {"policy_loss", "value_loss", "entropy"} <= set(first[0]) and float(first[0]["entropy"]) > 0


def _trainer(root: Path, envs: int = 6) -> ppo.Trainer:
    catalogue = load_catalogue()
    episodes = first_episodes(root / "train", 60)
    spec = PolicySpec(architecture="bag", memory=False)
    encoder = observation_encoder(spec, Vocabulary.build((e.instruction for e in episodes), observer_lexicon(catalogue)), catalogue)
    settings = ppo.PPOSettings(envs=envs, rollout=40, batch_size=64)
    torch.manual_seed(0)
    return ppo.Trainer(ppo.vector_env(episodes, settings, encoder, catalogue), build_policy(spec, encoder, catalogue), settings, seed=0)


def test_each_copy_keeps_its_current_episodes_instruction_encoding_and_acts_only_within_the_masks(learn_root: Path) -> None:
    trainer = _trainer(learn_root)
    (batch, instructions), successes, _ = trainer._rollout()
    assert successes or len(instructions) > trainer.env.num_envs  # episodes ended inside the rollout, so copies changed instructions
    now = trainer.env.observations()["instruction"]
    with torch.no_grad():
        assert torch.allclose(trainer.kept, trainer.policy.instruction(torch.from_numpy(now)))
    actions = batch["actions"].numpy()
    assert np.take_along_axis(trainer.masks, actions[..., None], axis=2).all()
    assert (trainer.masks.sum(2) < trainer.masks.shape[2]).any()  # the masks did forbid skills
    slots = trainer.slots  # each step's slot names the instruction that step's copy was playing
    assert np.array_equal(instructions[slots[0]], instructions[: trainer.env.num_envs])
    assert len(np.unique(slots)) == len(instructions)


def test_the_policy_gives_masked_skills_no_probability(learn_root: Path) -> None:
    trainer = _trainer(learn_root, envs=3)
    observations = {key: torch.from_numpy(value) for key, value in trainer.env.observations().items()}
    masks = torch.ones(3, len(trainer.env.actions), dtype=torch.bool)
    masks[:, 1:] = False
    masks[2, 5] = True
    with torch.no_grad():
        logits, values = trainer.policy(trainer.policy.instruction(observations["instruction"]), observations, masks)
    probabilities = torch.softmax(logits, dim=1)
    assert values.shape == (3,) and torch.equal(probabilities[:2, 0], torch.ones(2))
    assert torch.equal(probabilities[~masks], torch.zeros(int((~masks).sum()))) and 0 < float(probabilities[2, 5]) < 1
