"""LLaRP: the cached step against the whole-episode forward, episode-local attention, the frozen LM, checkpoints, bad input.

Every LM here is built from a config in the test (a one- or two-layer LLaMA, 32 wide); nothing downloads. The 40-episode
split (`root`, `episodes`, `vocabulary`) is conftest.py's.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import torch
from click.testing import CliRunner

from langbench.cli import cli
from langbench.env.dataset import EpisodeStore
from langbench.env.wrappers import Vocabulary
from langbench.errors import LangbenchError
from langbench.learn.llarp import LlarpPolicy, LlarpSpec, weights_digest
from langbench.learn.llarp_ppo import MINIBATCHES, ROLLOUT, Trainer, make_optimizer, vector_env
from langbench.learn import checkpoint
from langbench.learn.llarp_run import CHECKPOINT, LlarpSettings, _create, build_llarp_policy, load_llarp, train_llarp
from langbench.world import load_catalogue
from tests.one_line import assert_one_line_error

SCRATCH = "scratch:2:32"


def save_hf_model(path: Path, episodes: EpisodeStore, seed: int) -> Path:
    """A one-layer LLaMA causal LM and a word-level tokenizer, saved as a local pretrained model."""
    from tokenizers import Tokenizer, models, pre_tokenizers
    from transformers import LlamaConfig, LlamaForCausalLM, PreTrainedTokenizerFast

    words = sorted({w for e in episodes for w in e.instruction.lower().replace(".", " ").split()})
    tokens = {"[PAD]": 0, "[UNK]": 1, **{w: i + 2 for i, w in enumerate(words)}}
    tokenizer = Tokenizer(models.WordLevel(tokens, unk_token="[UNK]"))
    tokenizer.pre_tokenizer = pre_tokenizers.WhitespaceSplit()
    PreTrainedTokenizerFast(tokenizer_object=tokenizer, pad_token="[PAD]", unk_token="[UNK]").save_pretrained(path)
    torch.manual_seed(seed)
    LlamaForCausalLM(LlamaConfig(vocab_size=len(tokens), hidden_size=32, intermediate_size=64, num_hidden_layers=1,
                                 num_attention_heads=1, num_key_value_heads=1, max_position_embeddings=128)).save_pretrained(path)
    return path


def scratch_policy(vocabulary: Vocabulary, seed: int = 0) -> LlarpPolicy:
    torch.manual_seed(seed)
    return build_llarp_policy(LlarpSpec(SCRATCH), vocabulary, load_catalogue())[0]


def episode_observations(episodes: EpisodeStore, vocabulary: Vocabulary, policy: LlarpPolicy, index: int, seed: int) -> list[dict]:
    """The observations and masks of one episode played with random unmasked skills, from its start (marked) to its end."""
    env = vector_env(episodes, 1, vocabulary, vocabulary, policy.spec, load_catalogue())
    observations, _ = env.reset(seed=seed, options={"episode_index": index})
    rng, steps = np.random.default_rng(seed), []
    while True:
        mask = env.action_masks()
        steps.append({"observation": observations, "mask": mask, "start": not steps})
        observations, _, terminated, truncated, _ = env.step(np.array([rng.choice(np.flatnonzero(mask[0]))]))
        if terminated[0] or truncated[0]:
            return steps


def play(policy: LlarpPolicy, rows: list[list[dict]]) -> list[list[torch.Tensor]]:
    """Each row's steps through the cached step, all rows in one batch (a finished row restarts its last step); the logits."""
    state, logits = policy.initial_state(len(rows)), [[] for _ in rows]
    for t in range(max(len(steps) for steps in rows)):
        take = [steps[t] if t < len(steps) else {**steps[-1], "start": True} for steps in rows]
        observation = {k: torch.as_tensor(np.concatenate([s["observation"][k] for s in take])) for k in take[0]["observation"]}
        mask = torch.as_tensor(np.concatenate([s["mask"] for s in take]))
        out, _, state = policy.step(observation, state, torch.tensor([s["start"] for s in take]), mask)
        for i, steps in enumerate(rows):
            if t < len(steps):
                logits[i].append(out[i])
    return logits


def test_cached_rollout_gives_the_whole_episode_forward_distribution(episodes: EpisodeStore, vocabulary: Vocabulary) -> None:
    policy = scratch_policy(vocabulary)
    rows = [episode_observations(episodes, vocabulary, policy, i, seed=i) for i in (0, 1, 2)]
    cached = play(policy, rows)
    for steps, logits in zip(rows, cached):
        observations = {k: torch.as_tensor(np.concatenate([s["observation"][k] for s in steps]))[None] for k in steps[0]["observation"]}
        masks = torch.as_tensor(np.concatenate([s["mask"] for s in steps]))[None]
        with torch.no_grad():
            full, _ = policy.sequence(observations.pop("instruction")[:, 0], observations, torch.tensor([len(steps)]), masks)
        step_probs = torch.softmax(torch.stack(logits), -1)
        assert torch.allclose(step_probs, torch.softmax(full[0], -1), atol=1e-5)
    assert len({len(steps) for steps in rows}) > 1 or len(rows[0]) > 1  # rows of different lengths share the batch


def test_ppo_recomputes_the_rollout_log_probabilities(episodes: EpisodeStore, vocabulary: Vocabulary) -> None:
    """The update's whole-episode forward gives the log-probabilities the cached rollout acted with, step for step."""
    policy = scratch_policy(vocabulary)
    trainer = Trainer(vector_env(episodes, 4, vocabulary, vocabulary, policy.spec, load_catalogue()), policy, make_optimizer(policy), 0)
    trainer._rollout()  # the second rollout starts inside episodes: their earlier steps are context only
    batch, segments, _ = trainer._rollout()
    assert assert_update_recomputes_the_rollout(policy, batch, segments) == ROLLOUT * 4
    assert any(s.first > 0 for s in segments)


def assert_update_recomputes_the_rollout(policy: LlarpPolicy, batch: dict, segments: list) -> int:
    """Each segment's whole-episode forward gives the log-probabilities its rollout steps acted with; the steps checked."""
    covered = 0
    for s in segments:
        length = len(s.history["feedback"])
        taken = np.arange(s.first, length)
        times = s.first_time + taken - s.first
        masks = torch.ones(1, length, batch["masks"].shape[-1], dtype=torch.bool)
        masks[0, taken] = batch["masks"][times, s.env]
        with torch.no_grad():
            logits, _ = policy.sequence(torch.as_tensor(s.instruction)[None], {k: torch.as_tensor(v)[None] for k, v in s.history.items()},
                                        torch.tensor([length]), masks)
        log_probs = torch.distributions.Categorical(logits=logits[0, taken]).log_prob(batch["actions"][times, s.env])
        assert torch.allclose(log_probs, batch["log_probs"][times, s.env], atol=1e-4)
        covered += len(taken)
    return covered


def test_the_update_by_length_groups_equals_one_padded_forward(episodes: EpisodeStore, vocabulary: Vocabulary,
                                                             monkeypatch: pytest.MonkeyPatch) -> None:
    """Running a minibatch as several LM calls of like lengths changes neither the losses nor the trained weights."""
    from langbench.learn import llarp_ppo

    policy = scratch_policy(vocabulary)
    trainer = Trainer(vector_env(episodes, 8, vocabulary, vocabulary, policy.spec, load_catalogue()), policy, make_optimizer(policy), 0)
    trainer._rollout()
    batch, segments, _ = trainer._rollout()
    start = {k: v.clone() for k, v in policy.state_dict().items()}
    after = []
    for groups in (1, llarp_ppo.GROUPS):
        monkeypatch.setattr(llarp_ppo, "GROUPS", groups)
        policy.load_state_dict(start)
        optimizer = make_optimizer(policy)
        trainer.optimizer = optimizer
        losses = trainer._minibatch(batch, segments)
        after.append((losses, {k: v.clone() for k, v in policy.state_dict().items()}))
    assert len(llarp_ppo._by_length(segments, policy.pad_id)) > 1
    for key in after[0][0]:
        assert after[0][0][key] == pytest.approx(after[1][0][key], rel=1e-4, abs=1e-6)
    for key, value in after[0][1].items():
        assert torch.allclose(value, after[1][1][key], atol=1e-6), key
    assert not all(torch.equal(value, start[key]) for key, value in after[0][1].items())  # the update did train


def test_sequence_at_chosen_positions_equals_the_whole_output(episodes: EpisodeStore, vocabulary: Vocabulary) -> None:
    policy = scratch_policy(vocabulary)
    steps = episode_observations(episodes, vocabulary, policy, 0, seed=0)
    observations = {k: torch.as_tensor(np.concatenate([s["observation"][k] for s in steps]))[None] for k in steps[0]["observation"]}
    masks = torch.as_tensor(np.concatenate([s["mask"] for s in steps]))[None]
    instruction = observations.pop("instruction")[:, 0]
    positions = torch.arange(len(steps)).flip(0)
    with torch.no_grad():
        logits, values = policy.sequence(instruction, observations, torch.tensor([len(steps)]), masks)
        chosen, chosen_values = policy.sequence(instruction, observations, torch.tensor([len(steps)]), masks[0, positions],
                                                at=(torch.zeros_like(positions), positions))
    assert torch.allclose(chosen, logits[0, positions], atol=1e-6) and torch.allclose(chosen_values, values[0, positions], atol=1e-6)


def test_attention_never_crosses_an_episode_boundary(episodes: EpisodeStore, vocabulary: Vocabulary) -> None:
    """The same episode after two different previous episodes in the same row: the same logits."""
    policy = scratch_policy(vocabulary)
    before_a, before_b, after = (episode_observations(episodes, vocabulary, policy, i, seed=7) for i in (3, 4, 5))
    assert len(before_a) != len(before_b) or before_a[0]["observation"]["instruction"].tolist() != before_b[0]["observation"]["instruction"].tolist()
    logits = play(policy, [[*before_a, *after], [*before_b, *after]])
    tail = len(after)
    assert torch.allclose(torch.stack(logits[0][-tail:]), torch.stack(logits[1][-tail:]), atol=1e-5)


def test_instruction_positions_are_skipped(episodes: EpisodeStore, vocabulary: Vocabulary) -> None:
    """One output per observation; the first is o_1's (changing o_1 changes it), and it does not see o_2."""
    policy = scratch_policy(vocabulary)
    steps = episode_observations(episodes, vocabulary, policy, 0, seed=1)[:2]
    assert len(steps) == 2
    observations = {k: torch.as_tensor(np.concatenate([s["observation"][k] for s in steps]))[None] for k in steps[0]["observation"]}
    instruction = observations.pop("instruction")[:, 0]
    masks = torch.ones(1, 2, len(steps[0]["mask"][0]), dtype=torch.bool)
    with torch.no_grad():
        logits, values = policy.sequence(instruction, observations, torch.tensor([2]), masks)
        assert logits.shape[:2] == values.shape == (1, 2)
        changed_first = {k: v.clone() for k, v in observations.items()}
        changed_first["location"][0, 0] = (changed_first["location"][0, 0] + 1) % policy.view_spaces["location"].n
        assert not torch.allclose(policy.sequence(instruction, changed_first, torch.tensor([2]), masks)[0][0, 0], logits[0, 0])
        changed_second = {k: v.clone() for k, v in observations.items()}
        changed_second["feedback"][0, 1] = 0
        assert torch.allclose(policy.sequence(instruction, changed_second, torch.tensor([2]), masks)[0][0, 0], logits[0, 0], atol=1e-6)


def test_frozen_lm_is_bit_identical_after_training_and_the_adapters_are_not(root: Path, episodes: EpisodeStore, tmp_path: Path) -> None:
    from transformers import AutoModelForCausalLM

    model = save_hf_model(tmp_path / "lm", episodes, seed=1)
    settings = LlarpSettings(root / "train", tmp_path / "run", f"hf:{model}", steps=ROLLOUT * 4 * 2, envs=4)
    _create(settings, episodes, load_catalogue())
    initial = checkpoint.read(settings.out / CHECKPOINT)
    train_llarp(settings, episodes)  # resumes the step-0 run
    loaded = load_llarp(settings.out)
    assert loaded.meta["done"] == settings.steps
    original = AutoModelForCausalLM.from_pretrained(model, local_files_only=True).base_model.state_dict()
    assert all(torch.equal(original[k], v) for k, v in loaded.policy.lm.state_dict().items())
    trained = loaded.policy.trained_state()
    assert not any(k.startswith("lm.") for k in trained) and set(trained) == set(initial["policy"])  # only what trains is kept
    assert all(not torch.equal(initial["policy"][k], trained[k]) for k in ("observe.0.weight", "act.0.weight", "logits.weight"))


def test_checkpoint_round_trips(root: Path, episodes: EpisodeStore, tmp_path: Path) -> None:
    settings = LlarpSettings(root / "train", tmp_path / "run", SCRATCH, steps=ROLLOUT * 4, envs=4)
    train_llarp(settings, episodes)
    loaded = load_llarp(settings.out)
    saved = checkpoint.read(settings.out / CHECKPOINT)
    assert saved["done"] == loaded.meta["done"] and saved["done"] == ROLLOUT * 4 and saved["lm_digest"] == weights_digest(loaded.policy.lm)
    assert set(saved["policy"]) == set(loaded.policy.state_dict())  # scratch: the LM trained, so it is kept
    assert all(torch.equal(v, loaded.policy.state_dict()[k]) for k, v in saved["policy"].items())
    optimizer = make_optimizer(loaded.policy)
    optimizer.load_state_dict(loaded.optimizer_state)  # the optimizer's moments come back with it
    assert int(optimizer.state_dict()["state"][0]["step"]) == MINIBATCHES
    checkpoint.write(settings.out / CHECKPOINT, {"policy": [1, 2], "done": 0})
    with pytest.raises(LangbenchError, match="not a LLaRP checkpoint"):
        load_llarp(settings.out)


def test_a_checkpoint_used_with_another_lm_is_refused(root: Path, episodes: EpisodeStore, tmp_path: Path) -> None:
    model = save_hf_model(tmp_path / "lm", episodes, seed=1)
    settings = LlarpSettings(root / "train", tmp_path / "run", f"hf:{model}", steps=ROLLOUT * 4, envs=4)
    train_llarp(settings, episodes)
    other = save_hf_model(tmp_path / "other", episodes, seed=2)
    with pytest.raises(LangbenchError, match="trained with another LM"):
        train_llarp(LlarpSettings(root / "train", settings.out, f"hf:{other}", steps=ROLLOUT * 8, envs=4), episodes)
    save_hf_model(model, episodes, seed=2)  # the path now holds other weights
    with pytest.raises(LangbenchError, match="is not the one this run trained with"):
        load_llarp(settings.out)
    scratch = LlarpSettings(root / "train", tmp_path / "scratch", SCRATCH, steps=ROLLOUT * 4, envs=4)
    train_llarp(scratch, episodes)
    config = json.loads((scratch.out / "config.json").read_text())
    config["spec"]["llm"] = "scratch:1:32"
    (scratch.out / "config.json").write_text(json.dumps(config))
    with pytest.raises(LangbenchError, match="does not fit the policy"):
        load_llarp(scratch.out)


def test_evaluate_plays_a_llarp_run(root: Path, episodes: EpisodeStore, tmp_path: Path) -> None:
    """`evaluate --agent learned` plays the run; its greedy skills are the policy's argmax over the batched env's view."""
    out = tmp_path / "run"
    train_llarp(LlarpSettings(root / "train", out, SCRATCH, steps=ROLLOUT * 4, envs=4), episodes)
    played = CliRunner().invoke(cli, ["evaluate", "--agent", "learned", "--checkpoint", str(out), "--data", str(root), "--max-episodes", "2",
                                      "--log-dir", str(tmp_path / "log"), "--json"])
    assert played.exit_code == 0, played.output
    records = [json.loads(line) for line in (tmp_path / "log" / "trajectories.jsonl").read_text().splitlines()]
    assert len(records) == 2
    loaded = load_llarp(out)
    by_id = {episode.episode_id: i for i, episode in enumerate(episodes)}
    for record in records:
        env = vector_env(episodes, 1, loaded.vocabulary, loaded.vocabulary, loaded.policy.spec, load_catalogue())
        assert [step["skill"] for step in record["steps"]] == greedy_skills(loaded.policy, env, by_id[record["episode_id"]])


def test_train_envs_reaches_a_llarp_run_and_a_rerun_keeps_them(root: Path, tmp_path: Path) -> None:
    out = tmp_path / "run"
    train = ["train", "--algo", "ppo", "--policy", "llarp", "--llm", SCRATCH, "--data", str(root), "--out", str(out)]
    first = CliRunner().invoke(cli, [*train, "--envs", "4", "--steps", str(ROLLOUT * 4)])
    assert first.exit_code == 0, first.output
    assert json.loads((out / "config.json").read_text())["envs"] == 4 and load_llarp(out).meta["done"] == ROLLOUT * 4
    resumed = CliRunner().invoke(cli, [*train, "--steps", str(ROLLOUT * 8)])  # no --envs: the run's own
    assert resumed.exit_code == 0, resumed.output
    assert load_llarp(out).meta["done"] == ROLLOUT * 8
    other = CliRunner().invoke(cli, [*train, "--envs", "8", "--steps", str(ROLLOUT * 16)])
    assert_one_line_error(other, "another envs")


def greedy_skills(policy: LlarpPolicy, env: Any, index: int) -> list[str]:
    """The skills the greedy policy runs in episode `index` of a one-copy batched env (closed at the end)."""
    observations, _ = env.reset(seed=0, options={"episode_index": index})
    state, start, skills = policy.initial_state(1), True, []
    while True:
        logits, _, state = policy.step({k: torch.as_tensor(v) for k, v in observations.items()}, state, torch.tensor([start]),
                                       torch.as_tensor(env.action_masks()))
        action = int(logits[0].argmax())
        skills.append(env.actions[action].name)
        observations, _, terminated, truncated, _ = env.step(np.array([action]))
        start = False
        if terminated[0] or truncated[0]:
            env.close()
            return skills


@pytest.mark.parametrize(("arguments", "needles"), [
    (["--llm", "hf:{empty}"], ["--llm hf:", "no causal language model"]),
    (["--llm", "scratch:0:64"], ["scratch:0:64", "positive"]),
    (["--llm", "scratch:2:-8"], ["scratch:2:-8", "positive"]),
    (["--llm", "scratch:2:33"], ["scratch:2:33", "even"]),
    (["--llm", "gpt"], ["'gpt'", "scratch:LAYERS:WIDTH"]),
    ([], ["--policy llarp needs a language model"]),
])
def test_bad_llarp_input_is_one_line(root: Path, tmp_path: Path, arguments: list[str], needles: list[str]) -> None:
    (tmp_path / "empty").mkdir()
    arguments = [a.format(empty=tmp_path / "empty") for a in arguments]
    out = tmp_path / "run"
    result = CliRunner().invoke(cli, ["train", "--algo", "ppo", "--policy", "llarp", *arguments, "--data", str(root), "--out", str(out)])
    assert_one_line_error(result, *needles)
    assert not out.exists()


@pytest.mark.skipif(torch.cuda.is_available(), reason="asks for a GPU that is not there")
def test_a_gpu_that_is_not_there_is_one_line(root: Path, tmp_path: Path) -> None:
    out = tmp_path / "run"
    result = CliRunner().invoke(cli, ["train", "--algo", "ppo", "--policy", "llarp", "--llm", SCRATCH, "--device", "cuda", "--data", str(root),
                                      "--out", str(out)])
    assert_one_line_error(result, "--device cuda", "no GPU")
    assert not out.exists()


def test_llm_without_llarp_and_llarp_without_ppo_are_refused(root: Path, tmp_path: Path) -> None:
    runner = CliRunner()
    base = ["train", "--data", str(root), "--out", str(tmp_path / "run")]
    assert_one_line_error(runner.invoke(cli, [*base, "--algo", "ppo", "--llm", SCRATCH]), "add --policy llarp")
    assert_one_line_error(runner.invoke(cli, [*base, "--algo", "bc", "--policy", "llarp", "--llm", SCRATCH]), "use --algo ppo")


def test_the_same_seed_gives_the_same_checkpoint_bytes(root: Path, episodes: EpisodeStore, tmp_path: Path) -> None:
    runs = [LlarpSettings(root / "train", tmp_path / name, SCRATCH, seed=4, steps=ROLLOUT * 4, envs=4) for name in ("a", "b")]
    for settings in runs:
        train_llarp(settings, episodes)
    assert (runs[0].out / CHECKPOINT).read_bytes() == (runs[1].out / CHECKPOINT).read_bytes()
    other = LlarpSettings(root / "train", tmp_path / "c", SCRATCH, seed=5, steps=ROLLOUT * 4, envs=4)
    train_llarp(other, episodes)
    assert (other.out / CHECKPOINT).read_bytes() != (runs[0].out / CHECKPOINT).read_bytes()
