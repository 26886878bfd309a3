"""Instruction encoders: a bag of hashed word n-grams, a GRU learned from scratch on the train vocabulary, or a frozen Hugging Face model.

`--text-encoder bag` (default) hashes each word and each pair of adjacent words (zlib.crc32, the same
id in every process and on every machine) into one of `NGRAM_BUCKETS` ids and sums their learned
embeddings: no vocabulary, so a word train never used still keeps its own id instead of sharing the
unknown one. `--text-encoder scratch` embeds the run's own word ids (unknown words share one id) and
reads them with a GRU and as a bag of word pairs. `--text-encoder hf:NAME` loads NAME (a hub id or a local directory) with
transformers from local files only, so nothing downloads at run time, keeps it frozen as the paper's
LSTM-Flan keeps Flan-T5, and mean-pools its last hidden states over the instruction's tokens.
"""

from __future__ import annotations

import zlib
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from langbench.env.wrappers import words
from langbench.errors import LangbenchError

BAG = "bag"
SCRATCH = "scratch"
HF_PREFIX = "hf:"
NGRAM_BUCKETS = 1 << 15  # hashed n-gram ids: 30,000 train episodes hold 1,401 distinct n-grams, 58 of which share an id


def check_encoder_name(name: str) -> str:
    """The name itself if it is `bag`, `scratch` or `hf:NAME`, else a one-line error."""
    if name in (BAG, SCRATCH) or (name.startswith(HF_PREFIX) and len(name) > len(HF_PREFIX)):
        return name
    raise LangbenchError(f"--text-encoder {name!r}: use {BAG}, {SCRATCH} or {HF_PREFIX}NAME (a Hugging Face model id or directory)")


class HashedNgrams:
    """A `langbench.env.wrappers.Tokenizer` of hashed n-grams: word, word pair, next word, next pair, ... (0 pads).

    Interleaved so that a text longer than `length` ids loses its end, not all of its pairs.
    """

    def __init__(self, buckets: int = NGRAM_BUCKETS) -> None:
        self.buckets = buckets
        self.size = buckets + 1

    def encode(self, text: str, length: int) -> np.ndarray:
        said = words(text)
        grams = [gram for i, word in enumerate(said) for gram in (word, f"{word} {said[i + 1]}" if i + 1 < len(said) else None) if gram]
        out = np.zeros(length, np.int64)
        ids = [zlib.crc32(gram.encode("utf-8")) % self.buckets + 1 for gram in grams[:length]]
        out[: len(ids)] = ids
        return out


class HFTokenizer:
    """A transformers tokenizer as a `langbench.env.wrappers.Tokenizer`: fixed-length ids, padded with its pad id."""

    def __init__(self, tokenizer: Any) -> None:
        self.tokenizer = tokenizer
        self.pad_id = int(tokenizer.pad_token_id if tokenizer.pad_token_id is not None else 0)
        self.size = int(len(tokenizer))

    def encode(self, text: str, length: int) -> np.ndarray:
        ids = self.tokenizer(text, truncation=True, max_length=length, add_special_tokens=True)["input_ids"]
        out = np.full(length, self.pad_id, np.int64)
        out[: len(ids)] = ids
        return out


def load_hf(name: str) -> tuple[Any, HFTokenizer]:
    """The model and tokenizer of `hf:NAME` from local files; a one-line error when they are not there."""
    from transformers import AutoModel, AutoTokenizer
    from transformers.utils import logging as hf_logging

    model_name = name.removeprefix(HF_PREFIX)
    hf_logging.set_verbosity_error()
    try:
        tokenizer = AutoTokenizer.from_pretrained(model_name, local_files_only=True)
        model = AutoModel.from_pretrained(model_name, local_files_only=True)
    except (OSError, ValueError) as exc:
        where = "directory" if Path(model_name).exists() else "local Hugging Face cache"
        raise LangbenchError(f"--text-encoder {name}: cannot load it from the {where} (nothing is downloaded at run time; "
                             f"download it first, e.g. huggingface-cli download {model_name}): {str(exc).splitlines()[0]}") from None
    return model, HFTokenizer(tokenizer)


class ScratchText(nn.Module):
    """Word embeddings read two ways: a GRU over the instruction, and the max over its word pairs (a bag of bigrams).

    The bag lets an object's or receptacle's name reach the policy whatever the sentence around it,
    which a GRU alone learns slowly from a few thousand instructions. Id 0 pads and is skipped.
    """

    def __init__(self, vocabulary_size: int, embed: int, hidden: int) -> None:
        super().__init__()
        self.embed = nn.Embedding(vocabulary_size, embed, padding_idx=0)
        self.gru = nn.GRU(embed, hidden, batch_first=True)
        self.pairs = nn.Conv1d(embed, hidden, kernel_size=2, padding=1)
        self.output_dim = 2 * hidden

    def forward(self, ids: torch.Tensor) -> torch.Tensor:
        lengths = (ids != 0).sum(1).clamp(min=1)
        ids = ids[:, : int(lengths.max())]
        words = self.embed(ids)
        packed = nn.utils.rnn.pack_padded_sequence(words, lengths.cpu(), batch_first=True, enforce_sorted=False)
        _, last = self.gru(packed)
        pairs = torch.relu(self.pairs(words.transpose(1, 2)))[:, :, : ids.shape[1] + 1]
        inside = torch.arange(ids.shape[1] + 1)[None] <= lengths[:, None]  # pairs that touch a word
        return torch.cat([last[-1], pairs.masked_fill(~inside[:, None], 0).amax(2)], dim=1)


class BagText(nn.Module):
    """The sum of the instruction's n-gram embeddings; id 0 pads and is skipped.

    The embeddings start at zero, so an n-gram never seen in training adds nothing rather than noise.
    """

    def __init__(self, size: int, hidden: int) -> None:
        super().__init__()
        self.bag = nn.EmbeddingBag(size, hidden, mode="sum", padding_idx=0)
        nn.init.zeros_(self.bag.weight)
        self.output_dim = hidden

    def forward(self, ids: torch.Tensor) -> torch.Tensor:
        return self.bag(ids)


class FrozenHFText(nn.Module):
    """A pretrained transformers encoder, frozen; the mean of its last hidden states over non-pad tokens."""

    def __init__(self, name: str) -> None:
        super().__init__()
        model, tokenizer = load_hf(name)
        encoder = model.get_encoder() if hasattr(model, "get_encoder") and model.config.is_encoder_decoder else model
        self.model = encoder.eval()
        for parameter in self.model.parameters():
            parameter.requires_grad_(False)
        self.pad_id = tokenizer.pad_id
        self.output_dim = int(model.config.hidden_size if hasattr(model.config, "hidden_size") else model.config.d_model)

    def train(self, mode: bool = True) -> "FrozenHFText":
        super().train(mode)
        self.model.eval()  # frozen: dropout stays off
        return self

    def forward(self, ids: torch.Tensor) -> torch.Tensor:
        mask = ids != self.pad_id
        width = max(int(mask.sum(1).max()), 1)
        ids, mask = ids[:, :width], mask[:, :width]
        with torch.no_grad():
            hidden = self.model(input_ids=ids, attention_mask=mask.long()).last_hidden_state
        weights = mask.unsqueeze(-1).to(hidden.dtype)
        return (hidden * weights).sum(1) / weights.sum(1).clamp(min=1.0)


def text_module(name: str, vocabulary_size: int, embed: int, hidden: int) -> nn.Module:
    """The instruction encoder a run's `text_encoder` names (`vocabulary_size`: its tokenizer's ids)."""
    if name == BAG:
        return BagText(vocabulary_size, hidden)
    return ScratchText(vocabulary_size, embed, hidden) if name == SCRATCH else FrozenHFText(name)
