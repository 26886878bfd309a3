"""A checkpoint that holds data only: tensors as safetensors, everything around them as JSON, in one file.

A checkpoint is shared like a dataset, so reading one must never run code: a pickle (`torch.save`)
can run anything while it loads, even with torch's restricted `weights_only` unpickler, whose
allow-list has been bypassed before. Here a state is any tree of dicts (string or integer keys),
lists, tuples, tensors and JSON scalars: a policy's state dict, an optimizer's (integer-keyed) one,
a step count. `pack` moves each tensor into a flat safetensors table under its path in the tree
("policy/mlp.0.weight") and leaves a JSON skeleton that names it; `write` stores both in one
safetensors file (the skeleton in its header's metadata), atomically; `read` and `unpack` rebuild
the tree and refuse, in one line naming the file, anything else.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import torch
from safetensors import SafetensorError, safe_open
from safetensors.torch import save as save_tensors

from langbench.errors import LangbenchError
from langbench.files import atomic_write, regular_size

SKELETON = "langbench.state"  # the header metadata key that holds the JSON tree
TENSOR, INT_KEYS, TUPLE = "$tensor", "$int_keys", "$tuple"  # the skeleton's three tags


def pack(state: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, torch.Tensor]]:
    """The JSON skeleton of `state` and its tensors by path (copied: safetensors refuses tensors that share memory)."""
    tensors: dict[str, torch.Tensor] = {}

    def encode(value: Any, path: str) -> Any:
        if isinstance(value, torch.Tensor):
            tensors[path] = value.detach().cpu().clone().contiguous()
            return {TENSOR: path}
        if isinstance(value, Mapping):
            if all(isinstance(key, str) and not key.startswith("$") for key in value):
                return {key: encode(item, f"{path}/{key}") for key, item in value.items()}
            if all(isinstance(key, int) and not isinstance(key, bool) for key in value):
                return {INT_KEYS: {str(key): encode(item, f"{path}/{key}") for key, item in value.items()}}
            raise TypeError(f"a checkpoint's dict keys are all strings or all integers, not {list(value)[:3]} at {path}")
        if isinstance(value, tuple):
            return {TUPLE: [encode(item, f"{path}/{index}") for index, item in enumerate(value)]}
        if isinstance(value, list):
            return [encode(item, f"{path}/{index}") for index, item in enumerate(value)]
        if value is None or isinstance(value, (bool, int, float, str)):
            return value
        raise TypeError(f"a checkpoint holds tensors and JSON values, not {type(value).__name__} at {path}")

    skeleton = {key: encode(value, key) for key, value in state.items()}
    return skeleton, tensors


def unpack(skeleton: Any, tensors: Mapping[str, torch.Tensor]) -> Any:
    """The tree `pack` took apart; ValueError for a skeleton `pack` does not write or a tensor it does not hold."""
    if isinstance(skeleton, list):
        return [unpack(item, tensors) for item in skeleton]
    if isinstance(skeleton, dict):
        if TENSOR in skeleton:
            name = skeleton[TENSOR]
            if len(skeleton) != 1 or not isinstance(name, str) or name not in tensors:
                raise ValueError(f"a tensor reference {str(skeleton)[:80]} names no tensor of the file")
            return tensors[name]
        if INT_KEYS in skeleton or TUPLE in skeleton:
            tag, inner = next(iter(skeleton.items()))
            if len(skeleton) != 1:
                raise ValueError(f"{tag} stands alone in its object")
            if tag == TUPLE and isinstance(inner, list):
                return tuple(unpack(item, tensors) for item in inner)
            if tag == INT_KEYS and isinstance(inner, dict) and all(key.lstrip("-").isdigit() for key in inner):
                return {int(key): unpack(item, tensors) for key, item in inner.items()}
            raise ValueError(f"{tag} holds {type(inner).__name__}")
        if any(key.startswith("$") for key in skeleton):
            raise ValueError(f"unknown tag {next(k for k in skeleton if k.startswith('$'))!r}")
        return {key: unpack(item, tensors) for key, item in skeleton.items()}
    return skeleton


def encode(state: Mapping[str, Any]) -> bytes:
    """The bytes of one checkpoint file holding `state`."""
    skeleton, tensors = pack(state)
    return save_tensors(tensors, metadata={SKELETON: json.dumps(skeleton, allow_nan=False, separators=(",", ":"))})


def write(path: Path, state: Mapping[str, Any]) -> None:
    """`state` into `path`, all or nothing (a temporary sibling renamed over it)."""
    atomic_write(path, encode(state))


def read(path: Path) -> dict[str, Any]:
    """The state a checkpoint file holds; one LangbenchError naming the file for anything that is not one of ours."""
    try:
        regular_size(path)  # a FIFO or a device is refused before it is opened
        with safe_open(path, framework="pt", device="cpu") as handle:
            metadata = handle.metadata() or {}
            tensors = {name: handle.get_tensor(name) for name in handle.keys()}
    except FileNotFoundError:
        raise LangbenchError("no checkpoint here", path) from None
    except (SafetensorError, OSError) as exc:
        raise LangbenchError(f"not a safetensors file ({_first_line(exc)})", path) from None
    try:
        skeleton = json.loads(metadata[SKELETON])
        if not isinstance(skeleton, dict):
            raise ValueError("its state is not a JSON object")
        return unpack(skeleton, tensors)
    except KeyError:
        raise LangbenchError(f"not a langbench checkpoint: no {SKELETON!r} in its safetensors header", path) from None
    except (ValueError, TypeError, RecursionError) as exc:
        raise LangbenchError(f"not a langbench checkpoint: {_first_line(exc)}", path) from None


def _first_line(exc: BaseException) -> str:
    return (str(exc).splitlines() or [type(exc).__name__])[0]
