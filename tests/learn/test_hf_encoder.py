"""`--text-encoder hf:NAME` on a tiny BERT that the test builds and saves: loaded from local files, kept frozen."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from langbench.env.wrappers import words
from langbench.learn.agent import learned_agent_factory, load_policy
from langbench.learn.train import Algo, TrainSettings, train
from langbench.runs.loop import evaluate_dataset


@pytest.fixture(scope="module")
def tiny_bert(learn_root: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    from transformers import BertConfig, BertModel, BertTokenizerFast

    from langbench.env.dataset import load_episodes

    directory = tmp_path_factory.mktemp("tiny_bert")
    vocabulary = sorted({w for episode in load_episodes(learn_root / "train") for w in words(episode.instruction)})
    (directory / "vocab.txt").write_text("\n".join(["[PAD]", "[UNK]", "[CLS]", "[SEP]", "[MASK]", *vocabulary]) + "\n")
    BertTokenizerFast(vocab_file=str(directory / "vocab.txt")).save_pretrained(directory)
    torch.manual_seed(0)
    config = BertConfig(vocab_size=len(vocabulary) + 5, hidden_size=16, num_hidden_layers=1, num_attention_heads=2, intermediate_size=32)
    BertModel(config).save_pretrained(directory)
    return directory


def test_a_frozen_local_hugging_face_encoder_trains_and_plays(learn_root: Path, replay_cache: Path, tiny_bert: Path, tmp_path: Path) -> None:
    from transformers import AutoModel

    out = tmp_path / "hf"
    train(TrainSettings(Algo.BC, learn_root, out, seed=0, episodes=60, epochs=2, text_encoder=f"hf:{tiny_bert}", cache=replay_cache))
    loaded = load_policy(out)
    assert loaded.run.config.policy.text_encoder == f"hf:{tiny_bert}"
    pretrained = AutoModel.from_pretrained(tiny_bert, local_files_only=True).state_dict()
    trained = loaded.policy.text.model.state_dict()
    assert trained.keys() == pretrained.keys() and all(torch.equal(trained[k], pretrained[k]) for k in trained)  # frozen
    assert int(loaded.encoder.encode({**_observation(learn_root)})["instruction"][0]) == 2  # [CLS] from the BERT tokenizer
    assert evaluate_dataset(learn_root, learned_agent_factory(out), max_episodes=5).splits["train"].episodes == 5


def _observation(learn_root: Path) -> dict:
    from langbench.env import LanguageRearrangementEnv

    observation, _ = LanguageRearrangementEnv(learn_root / "train").reset(seed=0)
    return observation
