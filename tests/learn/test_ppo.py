"""PPO on the batched env: a killed and rerun run is the uninterrupted run; its hyperparameters live in config.json; its options."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import torch
from click.testing import CliRunner

from langbench.cli import cli
from langbench.errors import LangbenchError
from langbench.learn import ppo
from langbench.learn.rundir import Run
from langbench.learn.train import Algo, TrainSettings, train
from tests.one_line import assert_one_line_error

CHUNK = 8 * 128 * 4  # 8 envs, the default rollout and chunk


def _settings(root: Path, out: Path, cache: Path, steps: int) -> TrainSettings:
    return TrainSettings(Algo.PPO, root, out, seed=3, episodes=100, steps=steps, cache=cache, envs=8)


def _learned(rows: list[dict[str, str]]) -> list[dict[str, str]]:
    return [{key: value for key, value in row.items() if key not in ("seconds", "steps_per_second")} for row in rows]


def test_a_killed_and_rerun_run_is_the_uninterrupted_run(learn_root: Path, replay_cache: Path, tmp_path: Path,
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    whole = train(_settings(learn_root, tmp_path / "whole", replay_cache, 2 * CHUNK))
    chunks = [0]
    real = ppo.train_chunk

    def killed_in_the_second_chunk(model: object, timesteps: int, on_steps: object = None) -> dict[str, float]:
        chunks[0] += 1
        if chunks[0] == 2:
            real(model, timesteps // 2)  # half a chunk's rollouts, updates and draws happen, then the process dies
            raise KeyboardInterrupt
        return real(model, timesteps)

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
    real = ppo.make_model

    def recording(spec: object, settings: ppo.PPOSettings, *args: object, **kwargs: object) -> object:
        built.append(settings)
        model = real(spec, settings, *args, **kwargs)  # type: ignore[arg-type]
        assert (model.learning_rate, model.n_steps, model.batch_size, model.n_epochs, model.gamma, model.gae_lambda, model.ent_coef,
                model.vf_coef, model.max_grad_norm, model.n_envs) == (settings.learning_rate, settings.rollout, settings.batch_size,
                settings.epochs, settings.gamma, settings.gae_lambda, settings.ent_coef, settings.vf_coef, settings.max_grad_norm,
                settings.envs)
        return model

    monkeypatch.setattr(ppo, "make_model", recording)
    train(_settings(learn_root, out, replay_cache, 1024))
    train(TrainSettings(Algo.PPO, learn_root, out, seed=3, episodes=100, steps=2048, cache=replay_cache))  # resumed: no --envs
    recorded = json.loads((out / "config.json").read_text())["ppo"]
    assert recorded == {**ppo.PPOSettings().to_json(), "envs": 8}
    assert built == [ppo.PPOSettings.from_json(recorded)] * 2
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


def test_tensorboard_logs_go_through_stable_baselines3s_writer(learn_root: Path, replay_cache: Path, tmp_path: Path) -> None:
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
