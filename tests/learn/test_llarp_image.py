"""LLaRP's --observation image: batched frames against the single env's, the frozen image encoder, the cached step, checkpoints, bad input.

Every vision model here is a one-layer ViT on 32-pixel frames built from a config in the test; nothing downloads.
The 40-episode split (`root`, `episodes`, `vocabulary`) is conftest.py's.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch
from click.testing import CliRunner

from langbench.cli import cli
from langbench.env.actions import SkillKind
from langbench.env.dataset import EpisodeStore
from langbench.env.env import LanguageRearrangementEnv
from langbench.env.vector import LanguageRearrangementVectorEnv
from langbench.env.vector_camera import VectorCamera
from langbench.env.wrappers import Vocabulary
from langbench.errors import LangbenchError
from langbench.learn import checkpoint
from langbench.learn.llarp_image import IMAGE, CameraObservations, ImageEncoder
from langbench.learn.llarp_ppo import ROLLOUT, Trainer, make_optimizer, vector_env
from langbench.learn.llarp_run import CHECKPOINT, LlarpSettings, _create, load_llarp, train_llarp
from langbench.world import load_catalogue
from tests.learn.test_llarp import SCRATCH, assert_update_recomputes_the_rollout, greedy_skills, save_hf_model
from tests.one_line import assert_one_line_error

SIZE = 32


def save_vit(path: Path, seed: int) -> Path:
    """A one-layer ViT on 32-pixel frames and its image processor, saved as a local pretrained model."""
    from transformers import ViTConfig, ViTImageProcessor, ViTModel

    torch.manual_seed(seed)
    ViTModel(ViTConfig(image_size=SIZE, patch_size=8, hidden_size=32, num_hidden_layers=1, num_attention_heads=2,
                       intermediate_size=64)).save_pretrained(path)
    ViTImageProcessor(size={"height": SIZE, "width": SIZE}).save_pretrained(path)
    return path


@pytest.fixture(scope="module")
def vit(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return save_vit(tmp_path_factory.mktemp("vit") / "vit", seed=1)


def image_settings(root: Path, out: Path, vit: Path, steps: int = ROLLOUT * 4) -> LlarpSettings:
    return LlarpSettings(root / "train", out, SCRATCH, steps=steps, envs=4, image_encoder=f"hf:{vit}")


def test_batched_frames_equal_the_single_env_rgb(episodes: EpisodeStore) -> None:
    """Copy i's frame is the single env's `rgb` bit for bit, step by step, after picks, places, opens and closes; two copies
    of one episode with different histories share a camera, and cameras are evicted and reloaded (two kept for five episodes)."""
    rounds = [(0, 1, 2), (3, 3, 4), (5, 6, 0)]
    batched = LanguageRearrangementVectorEnv(episodes, num_envs=3)
    camera = VectorCamera(batched, SIZE, cameras=2)
    singles = [LanguageRearrangementEnv(episodes, rgb=True, rgb_size=SIZE) for _ in range(3)]
    moving = np.array([a.kind is not SkillKind.STOP for a in batched.actions])
    handling = moving & np.array([a.kind is not SkillKind.NAV for a in batched.actions])
    rng, verbs, compared = np.random.default_rng(0), set(), 0
    for chosen in rounds:
        batched.reset(options={"episode_index": list(chosen)})
        frames = [env.reset(options={"episode_index": e})[0]["rgb"] for env, e in zip(singles, chosen)]
        for _ in range(24):
            for key, frame in zip(camera.update(), frames):
                assert np.array_equal(camera.render(key), frame)
                compared += 1
            actions = np.array([rng.choice(np.flatnonzero(mask & handling if (mask & handling).any() and rng.random() < 0.6 else mask & moving))
                                for mask in batched.action_masks()])  # mostly picks, places, opens and closes; never STOP
            steps = [env.step(int(a)) for env, a in zip(singles, actions)]
            verbs.update(batched.actions[a].verb for a, step in zip(actions, steps) if not step[4]["invalid"])
            _, _, terminated, truncated, _ = batched.step(actions)
            if (terminated | truncated).any():
                break
            frames = [step[0]["rgb"] for step in steps]
    assert {"pick", "place", "open", "close"} <= verbs and compared > 100
    camera.close()


def test_cached_rollout_with_images_gives_the_whole_episode_forward(root: Path, episodes: EpisodeStore, vocabulary: Vocabulary, vit: Path,
                                                                    tmp_path: Path) -> None:
    """The update's whole-episode forward over the stored embeddings gives the log-probabilities the cached rollout acted with."""
    loaded = load_llarp(_create(image_settings(root, tmp_path / "run", vit), episodes, load_catalogue()))
    policy, spec = loaded.policy, loaded.policy.spec
    env = CameraObservations(vector_env(episodes, 4, loaded.vocabulary, loaded.tokenizer, spec, load_catalogue()), loaded.image, SIZE)
    trainer = Trainer(env, policy, make_optimizer(policy), 0)
    trainer._rollout()
    batch, segments, _ = trainer._rollout()
    for s in segments:
        assert s.history[IMAGE].dtype == np.float32 and s.history[IMAGE].shape[1] == loaded.image.width  # embeddings, not pixels
    assert assert_update_recomputes_the_rollout(policy, batch, segments) == ROLLOUT * 4
    history = np.concatenate([s.history[IMAGE] for s in segments])
    assert len(np.unique(history, axis=0)) > 1  # the frames differ, and so do their embeddings
    assert 0.0 < env.hit_rate < 1.0
    env.close()


def test_frozen_image_encoder_is_bit_identical_after_training_and_the_adapters_are_not(root: Path, episodes: EpisodeStore, vit: Path,
                                                                                       tmp_path: Path) -> None:
    settings = image_settings(root, tmp_path / "run", vit, steps=ROLLOUT * 4 * 2)
    _create(settings, episodes, load_catalogue())
    initial = checkpoint.read(settings.out / CHECKPOINT)
    train_llarp(settings, episodes)
    loaded = load_llarp(settings.out)
    assert loaded.meta["done"] == settings.steps and loaded.image is not None
    fresh = ImageEncoder(f"hf:{vit}")
    assert all(torch.equal(fresh.model.state_dict()[k], v) for k, v in loaded.image.model.state_dict().items())
    assert not any(p.requires_grad for p in loaded.image.model.parameters())
    trained = loaded.policy.trained_state()
    assert set(trained) == set(initial["policy"]) and not any("vit" in k or "embeddings.patch" in k for k in trained)
    width = loaded.policy.observe[0].in_features
    assert width == initial["policy"]["observe.0.weight"].shape[1] and loaded.image.width == 32  # the embedding is one more input
    assert all(not torch.equal(initial["policy"][k], trained[k]) for k in ("observe.0.weight", "act.0.weight", "logits.weight"))


def test_an_image_run_round_trips_and_evaluate_plays_it(root: Path, episodes: EpisodeStore, vit: Path, tmp_path: Path) -> None:
    """The checkpoint holds what trained and the config the image encoder's identity; `evaluate --agent learned` plays the run
    on the env's frames, its greedy skills the policy's argmax over the batched env's frames."""
    out = tmp_path / "run"
    train_llarp(image_settings(root, out, vit), episodes)
    config = json.loads((out / "config.json").read_text())
    loaded = load_llarp(out)
    assert config["image"] == {"name": f"hf:{vit}", "digest": loaded.image.digest, "size": SIZE}
    assert config["spec"]["image_encoder"] == f"hf:{vit}" and config["spec"]["image_size"] == SIZE
    saved = checkpoint.read(out / CHECKPOINT)
    assert set(saved["policy"]) == set(loaded.policy.state_dict()) and all(torch.equal(v, loaded.policy.state_dict()[k]) for k, v in saved["policy"].items())
    played = CliRunner().invoke(cli, ["evaluate", "--agent", "learned", "--checkpoint", str(out), "--data", str(root), "--max-episodes", "2",
                                      "--log-dir", str(tmp_path / "log"), "--json"])
    assert played.exit_code == 0, played.output
    records = [json.loads(line) for line in (tmp_path / "log" / "trajectories.jsonl").read_text().splitlines()]
    assert len(records) == 2
    by_id = {episode.episode_id: i for i, episode in enumerate(episodes)}
    for record in records:
        env = CameraObservations(vector_env(episodes, 1, loaded.vocabulary, loaded.tokenizer, loaded.policy.spec, load_catalogue()),
                                 loaded.image, SIZE)  # the frames' embeddings, as the run saw them
        assert [step["skill"] for step in record["steps"]] == greedy_skills(loaded.policy, env, by_id[record["episode_id"]])


def test_another_image_encoder_or_observation_is_refused(root: Path, episodes: EpisodeStore, tmp_path: Path) -> None:
    vit = save_vit(tmp_path / "vit", seed=1)
    settings = image_settings(root, tmp_path / "run", vit)
    train_llarp(settings, episodes)
    other = save_vit(tmp_path / "other", seed=2)
    with pytest.raises(LangbenchError, match="trained with another image encoder"):
        train_llarp(image_settings(root, settings.out, other, steps=ROLLOUT * 8), episodes)
    with pytest.raises(LangbenchError, match=r"trained with another observation \('image', not 'text'\)"):
        train_llarp(LlarpSettings(root / "train", settings.out, SCRATCH, steps=ROLLOUT * 8, envs=4), episodes)
    text = LlarpSettings(root / "train", tmp_path / "text", SCRATCH, steps=ROLLOUT * 4, envs=4)
    train_llarp(text, episodes)
    with pytest.raises(LangbenchError, match=r"trained with another observation \('text', not 'image'\)"):
        train_llarp(image_settings(root, text.out, vit, steps=ROLLOUT * 8), episodes)
    save_vit(vit, seed=2)  # the path now holds other weights
    with pytest.raises(LangbenchError, match="image encoder at hf:.* is not the one this run trained with"):
        load_llarp(settings.out)


@pytest.mark.parametrize(("arguments", "needles"), [
    (["--observation", "image"], ["--observation image needs", "--image-encoder hf:PATH"]),
    (["--image-encoder", "hf:{vit}"], ["--image-encoder", "add --observation image"]),
    (["--image-size", "64"], ["--image-size", "add --observation image"]),
    (["--observation", "image", "--image-encoder", "hf:{empty}"], ["--image-encoder hf:", "no vision model"]),
    (["--observation", "image", "--image-encoder", "hf:{lm}"], ["--image-encoder hf:", "no vision model"]),
    (["--observation", "image", "--image-encoder", "vit"], ["'vit'", "hf:PATH"]),
])
def test_bad_image_input_is_one_line(root: Path, episodes: EpisodeStore, vit: Path, tmp_path: Path, arguments: list[str],
                                     needles: list[str]) -> None:
    (tmp_path / "empty").mkdir()
    lm = save_hf_model(tmp_path / "lm", episodes, seed=1)
    arguments = [a.format(empty=tmp_path / "empty", vit=vit, lm=lm) for a in arguments]
    out = tmp_path / "run"
    result = CliRunner().invoke(cli, ["train", "--algo", "ppo", "--policy", "llarp", "--llm", SCRATCH, *arguments, "--data", str(root),
                                      "--out", str(out)])
    assert_one_line_error(result, *needles)
    assert not out.exists()


def test_image_options_without_llarp_are_refused(root: Path, vit: Path, tmp_path: Path) -> None:
    base = ["train", "--data", str(root), "--out", str(tmp_path / "run")]
    for arguments in (["--algo", "ppo", "--policy", "bag", "--observation", "image", "--image-encoder", f"hf:{vit}"],
                      ["--algo", "bc", "--image-encoder", f"hf:{vit}"]):
        assert_one_line_error(CliRunner().invoke(cli, [*base, *arguments]), "go with --policy llarp only")
    assert not (tmp_path / "run").exists()
