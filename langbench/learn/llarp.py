"""LLaRP: a transformer language model that reads the instruction and then one embedded observation per step.

The paper's policy (Section 3, appendix "LLaRP details"): the instruction goes in as the LM's own
token embeddings; each observation (symbolic view, agent memory, feedback line) goes through a learned
observation encoder, an MLP onto the LM's embedding size; the sequence [instruction, o_1 .. o_t] runs
through the LM, attention inside the current episode only (the context is the episode's 32-step
horizon); the action output module (2-layer MLP, ReLU, LayerNorm, hidden 512) maps each observation
position's hidden state to masked skill logits and a value, the k instruction positions skipped.
With `--observation image` the camera's overview, embedded by a frozen vision model
(learn/llarp_image.py), is one more input of the observation encoder (observations["image"]).
`--llm hf:PATH` loads a pretrained causal LM from local files and freezes it (LLaRP); `--llm
scratch:LAYERS:WIDTH` builds a LLaMA-architecture transformer from a config and trains it whole
(LLaRP-Scratch). Acting uses the LM's key-value cache: `step` adds one position per copy. Training
recomputes whole episodes with `sequence`. The interface is the episode policies' own
(`initial_state`, `step`, `sequence`), so the learned agent plays it like them.
"""

from __future__ import annotations

import hashlib
import inspect
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from gymnasium import spaces
from torch import nn
from torch.nn import functional as F

from langbench.domain import DOMAIN
from langbench.errors import LangbenchError
from langbench.learn.encoders import HFTokenizer

HORIZON = DOMAIN.budget  # the paper's context: the episode's 32 steps
MASKED = -1e9  # a masked skill's logit (finite: an all-masked padding row stays NaN-free)
HF, SCRATCH = "hf:", "scratch:"
TEXT_KEYS = ("instruction", "feedback")
State = dict[str, torch.Tensor]


@dataclass(frozen=True)
class LlarpSpec:
    """What rebuilds a LLaRP policy (config.json's `spec`): the LM, the camera's encoder and the adapters' sizes."""

    llm: str
    instruction_length: int = 32  # tokens; the longest train instruction has 28 words
    feedback_length: int = 64
    feedback_embed: int = 32
    observation_hidden: int = 256
    action_hidden: int = 512  # the paper's action output module
    learning_rate: float = 3e-4  # the paper's (AdamW)
    image_encoder: str | None = None  # --observation image: hf:PATH of the frozen vision model; None reads no frames
    image_size: int | None = None  # the camera's side in pixels (with image_encoder)

    @property
    def frozen(self) -> bool:
        return self.llm.startswith(HF)

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


def check_llm(name: str | None) -> str:
    """`name` itself when it is hf:PATH or scratch:LAYERS:WIDTH with positive sizes; a one-line error otherwise."""
    usage = "use --llm scratch:LAYERS:WIDTH (a transformer trained from scratch) or hf:PATH (a local pretrained causal LM, frozen)"
    if name is None:
        raise LangbenchError(f"--policy llarp needs a language model: {usage}")
    if name.startswith(HF) and len(name) > len(HF):
        return name
    if name.startswith(SCRATCH):
        parts = name[len(SCRATCH):].split(":")
        if not (len(parts) == 2 and all(p.isdigit() and int(p) > 0 for p in parts)):
            raise LangbenchError(f"--llm {name}: LAYERS and WIDTH must be positive whole numbers (e.g. scratch:2:128)")
        if int(parts[1]) % 2:
            raise LangbenchError(f"--llm {name}: WIDTH must be even (the rotary position embedding turns pairs of dimensions)")
        return name
    raise LangbenchError(f"--llm {name!r}: {usage}")


def scratch_config(name: str, vocabulary_size: int, instruction_length: int) -> Any:
    """The LLaMA-architecture config of scratch:LAYERS:WIDTH (heads of 32 dimensions, the MLP 4 times as wide)."""
    from transformers import LlamaConfig

    layers, width = (int(p) for p in name[len(SCRATCH):].split(":"))
    heads = width // 32 if width % 32 == 0 else 1
    return LlamaConfig(vocab_size=vocabulary_size, hidden_size=width, intermediate_size=4 * width, num_hidden_layers=layers,
                       num_attention_heads=heads, num_key_value_heads=heads, max_position_embeddings=instruction_length + HORIZON + 1,
                       attn_implementation="sdpa")


def load_llm(name: str, vocabulary_size: int, instruction_length: int) -> tuple[nn.Module, HFTokenizer | None]:
    """The LM (the decoder without its language-model head) and, for hf:, its tokenizer; nothing downloads."""
    if name.startswith(SCRATCH):
        from transformers import LlamaModel

        return LlamaModel(scratch_config(name, vocabulary_size, instruction_length)), None
    from transformers import AutoModelForCausalLM, AutoTokenizer
    from transformers.utils import logging as hf_logging

    path = name[len(HF):]
    hf_logging.set_verbosity_error()
    try:
        tokenizer = AutoTokenizer.from_pretrained(path, local_files_only=True)
        model = AutoModelForCausalLM.from_pretrained(path, local_files_only=True)
    except (OSError, ValueError, KeyError) as exc:
        where = "directory" if Path(path).exists() else "local Hugging Face cache"
        raise LangbenchError(f"--llm {name}: no causal language model and tokenizer in the {where} "
                             f"(nothing is downloaded at run time): {str(exc).splitlines()[0]}") from None
    return model.base_model, HFTokenizer(tokenizer)


def weights_digest(module: nn.Module) -> str:
    """sha256 of a module's tensors (names, dtypes, shapes, bytes) in name order: the LM's identity in a checkpoint."""
    return tensors_digest(module.state_dict())


def tensors_digest(tensors: Mapping[str, torch.Tensor]) -> str:
    """sha256 of named tensors (names, dtypes, shapes, bytes) in name order."""
    digest = hashlib.sha256()
    for name, tensor in sorted(tensors.items()):
        flat = tensor.detach().cpu().contiguous().reshape(-1)
        digest.update(f"{name}\0{flat.dtype}\0{tuple(tensor.shape)}\0".encode())
        digest.update(flat.view(torch.uint8).numpy().tobytes())
    return digest.hexdigest()


def _layer_kv(cache: Any, layer: int) -> tuple[torch.Tensor, torch.Tensor]:
    """One layer's keys and values [B, heads, T, dim] from a transformers DynamicCache (old and new layouts)."""
    if hasattr(cache, "layers"):
        return cache.layers[layer].keys, cache.layers[layer].values
    return cache.key_cache[layer], cache.value_cache[layer]


class LlarpPolicy(nn.Module):
    """The LM between the observation encoder and the action output module (see the module docstring)."""

    def __init__(self, spec: LlarpSpec, lm: nn.Module, space: spaces.Dict, actions: int, pad_id: int = 0) -> None:
        super().__init__()
        self.spec, self.lm, self.actions, self.pad_id = spec, lm, actions, pad_id
        if spec.frozen:
            lm.requires_grad_(False)
        self.width = int(lm.config.hidden_size)
        self.view_spaces = {key: space[key] for key in space.spaces if key not in TEXT_KEYS}
        self.feedback = nn.EmbeddingBag(int(space["feedback"].high.max()) + 1, spec.feedback_embed, mode="mean", padding_idx=0)
        view = sum(_width(s) for s in self.view_spaces.values())
        self.observe = nn.Sequential(nn.Linear(view + spec.feedback_embed, spec.observation_hidden), nn.ReLU(),
                                     nn.Linear(spec.observation_hidden, self.width))
        self.act = nn.Sequential(nn.Linear(self.width, spec.action_hidden), nn.ReLU(), nn.LayerNorm(spec.action_hidden))
        self.logits = nn.Linear(spec.action_hidden, actions)
        self.value = nn.Linear(spec.action_hidden, 1)
        self._cache_arg = "cache" if "cache" in inspect.signature(lm.forward).parameters else "past_key_values"
        self._kv_shape = self._probe()

    def train(self, mode: bool = True) -> "LlarpPolicy":
        super().train(mode)
        if self.spec.frozen:
            self.lm.eval()  # a frozen LM keeps its dropout off
        return self

    @property
    def device(self) -> torch.device:
        return self.logits.weight.device

    def trained_state(self) -> dict[str, torch.Tensor]:
        """The tensors that train (the LM's too for scratch:), which is all a checkpoint holds."""
        return {k: v for k, v in self.state_dict().items() if not (self.spec.frozen and k.startswith("lm."))}

    # -- acting, one position per step through the key-value cache ------------------------------------------------------------

    def initial_state(self, batch: int) -> State:
        """An empty cache per row: [B, slots, layers, heads, dim] keys and values, the valid slots and the steps taken."""
        layers, heads, dim = self._kv_shape
        slots = self.spec.instruction_length + HORIZON
        dtype, device = next(self.lm.parameters()).dtype, self.device
        return {"keys": torch.zeros(batch, slots, layers, heads, dim, dtype=dtype, device=device),
                "values": torch.zeros(batch, slots, layers, heads, dim, dtype=dtype, device=device),
                "valid": torch.zeros(batch, slots, dtype=torch.bool, device=device), "length": torch.zeros(batch, dtype=torch.long, device=device)}

    @torch.no_grad()
    def step(self, observation: dict[str, torch.Tensor], state: State, episode_start: torch.Tensor,
             masks: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, State]:
        """One step of B rows: masked logits [B, A], values [B] and the state (updated in place and returned).

        Rows with `episode_start` forget their cache and read their instruction first. Inputs move to the policy's device.
        """
        k, device = self.spec.instruction_length, self.device
        observation = {key: value.to(device) for key, value in observation.items()}
        starts, masks = episode_start.to(device).bool(), masks.to(device)
        if starts.any():
            rows = starts.nonzero().squeeze(1)
            ids = observation["instruction"][rows].long()
            keys, values, valid = self._prefill(ids)
            state["keys"][rows, :k], state["values"][rows, :k] = keys, values
            state["valid"][rows] = False
            state["valid"][rows, :k] = valid
            state["length"][rows] = 0
        length = state["length"]
        if int(length.max()) >= HORIZON:
            raise LangbenchError(f"an episode went past the {HORIZON}-step context of the LLaRP policy without an episode start")
        span = k + int(length.max())
        cache = self._cache(state["keys"][:, :span], state["values"][:, :span])
        batch = len(length)
        attention = torch.cat([state["valid"][:, :span], torch.ones(batch, 1, dtype=torch.bool, device=device)], 1).long()
        embedded = self._observe({key: value[:, None] for key, value in observation.items()})
        out = self.lm(inputs_embeds=embedded, attention_mask=attention, position_ids=(k + length)[:, None], use_cache=True,
                      **{self._cache_arg: cache})
        rows, slot = torch.arange(batch, device=device), k + length
        new = [_layer_kv(cache, layer) for layer in range(self._kv_shape[0])]
        state["keys"][rows, slot] = torch.stack([key[:, :, -1] for key, _ in new], 1)
        state["values"][rows, slot] = torch.stack([value[:, :, -1] for _, value in new], 1)
        state["valid"][rows, slot] = True
        state["length"] = length + 1
        logits, values = self._heads(out.last_hidden_state[:, 0], masks)
        return logits, values, state

    # -- training, whole episodes with the episode-local mask ----------------------------------------------------------------

    def sequence(self, instruction: torch.Tensor, observations: dict[str, torch.Tensor], lengths: torch.Tensor,
                 masks: torch.Tensor, at: tuple[torch.Tensor, torch.Tensor] | None = None) -> tuple[torch.Tensor, torch.Tensor]:
        """S episodes from their start: instruction [S, k], observations [S, L, ...] of which the first `lengths` are real.

        Masked logits [S, L, A] and values [S, L] at the observation positions (the instruction's are skipped).
        With `at` = (episodes, positions), [N] each, only those N positions: logits [N, A] and values [N], masks
        [N, A]; the action module, wider than a small LM, then runs where it is needed and not on the padding.
        The instruction's trailing padding columns are dropped (masked either way); positions stay as `step` gives them.
        """
        k, steps, device = self.spec.instruction_length, observations["feedback"].shape[1], self.device
        observations = {key: value.to(device) for key, value in observations.items()}
        instruction, lengths, masks = instruction.to(device), lengths.to(device), masks.to(device)
        valid = self._instruction_valid(instruction.long())
        used = int(valid.sum(1).max())
        text = self.lm.get_input_embeddings()(instruction[:, :used].long())
        inputs = torch.cat([text, self._observe(observations)], 1)
        real = torch.arange(steps, device=device)[None] < lengths[:, None]
        attention = torch.cat([valid[:, :used], real], 1).long()
        positions = torch.cat([torch.arange(used, device=device), k + torch.arange(steps, device=device)])[None].expand(len(instruction), -1)
        hidden = self.lm(inputs_embeds=inputs, attention_mask=attention, position_ids=positions, use_cache=False).last_hidden_state[:, used:]
        if at is not None:
            hidden = hidden[at[0].to(device), at[1].to(device)]
        return self._heads(hidden, masks)

    # -- inside ---------------------------------------------------------------------------------------------------------------

    def _instruction_valid(self, ids: torch.Tensor) -> torch.Tensor:
        valid = ids != self.pad_id
        valid[:, 0] = True  # an instruction has a first token: no query is left with nothing to attend to
        return valid

    def _prefill(self, ids: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """The instruction's keys and values [R, k, layers, heads, dim] and its valid positions."""
        valid = self._instruction_valid(ids)
        cache = self._cache(None, None)
        self.lm(inputs_embeds=self.lm.get_input_embeddings()(ids), attention_mask=valid.long(),
                position_ids=torch.arange(ids.shape[1], device=ids.device)[None].expand(len(ids), -1), use_cache=True,
                **{self._cache_arg: cache})
        layers = [_layer_kv(cache, layer) for layer in range(self._kv_shape[0])]
        return (torch.stack([key.transpose(1, 2) for key, _ in layers], 2), torch.stack([value.transpose(1, 2) for _, value in layers], 2),
                valid)

    def _cache(self, keys: torch.Tensor | None, values: torch.Tensor | None) -> Any:
        from transformers import DynamicCache

        cache = DynamicCache()
        if keys is not None and values is not None:
            for layer in range(keys.shape[2]):
                cache.update(keys[:, :, layer].transpose(1, 2), values[:, :, layer].transpose(1, 2), layer)
        return cache

    @torch.no_grad()
    def _probe(self) -> tuple[int, int, int]:
        """(layers, key-value heads, head dim) as the LM's own cache lays them out."""
        cache = self._cache(None, None)
        weight = next(self.lm.parameters())
        self.lm(inputs_embeds=torch.zeros(1, 1, self.width, dtype=weight.dtype, device=weight.device), use_cache=True,
                **{self._cache_arg: cache})
        layers = len(cache.layers) if hasattr(cache, "layers") else len(cache.key_cache)
        key, _ = _layer_kv(cache, 0)
        return layers, int(key.shape[1]), int(key.shape[3])

    def _observe(self, observations: dict[str, torch.Tensor]) -> torch.Tensor:
        """[..., T] observations -> [..., T, width] embeddings in the LM's dtype."""
        lead = observations["feedback"].shape[:-1]
        parts = [_features(observations[key], space, len(lead)) for key, space in self.view_spaces.items()]
        feedback = self.feedback(observations["feedback"].long().reshape(-1, observations["feedback"].shape[-1])).reshape(*lead, -1)
        return self.observe(torch.cat([*parts, feedback], -1)).to(next(self.lm.parameters()).dtype)

    def _heads(self, hidden: torch.Tensor, masks: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        trunk = self.act(hidden.float())
        return torch.where(masks.bool(), self.logits(trunk), MASKED), self.value(trunk).squeeze(-1)


def _width(space: spaces.Space[Any]) -> int:
    if isinstance(space, spaces.Discrete):
        return int(space.n)
    if isinstance(space, spaces.MultiDiscrete):
        return int(np.asarray(space.nvec).size * np.asarray(space.nvec).max())
    return int(np.prod(space.shape))


def _features(value: torch.Tensor, space: spaces.Space[Any], lead: int) -> torch.Tensor:
    """One observation key as floats: one-hot for Discrete and MultiDiscrete, the numbers themselves otherwise."""
    if isinstance(space, spaces.Discrete):
        return F.one_hot(value.long(), int(space.n)).float()
    if isinstance(space, spaces.MultiDiscrete):
        return F.one_hot(value.long(), int(np.asarray(space.nvec).max())).float().flatten(lead)
    return value.float().flatten(lead)
