"""LLaRP's `--observation image`: the robot's camera overview through a frozen pretrained vision model.

The paper feeds egocentric frames through a frozen visual encoder (VC-1); here `--image-encoder
hf:PATH` is a local vision model that transformers' AutoModel and AutoImageProcessor load (a ViT,
CLIP or SigLIP vision tower, DINOv2), from local files only, frozen: eval mode, no gradients, a
no_grad forward. A frame's embedding is the mean of the model's last hidden state over its tokens
(every family has one, with or without a CLS token; a pooler is left alone, as some checkpoints
lack its weights and would get fresh random ones). The embedding is one more input of LLaRP's
observation encoder MLP, beside the symbolic view and the feedback line, as observations["image"].

In training, env/vector_camera.py draws each copy's frame from the batched env's state, and
`CameraObservations` keeps embeddings by frame key (an LRU of FRAME_CACHE), so a state seen before
costs neither a frame nor a forward. Rollouts store embeddings, not pixels, so PPO's update never
reruns the vision model: exact, because it is frozen. The model's identity is its name and a sha256
of the weights it loaded, which a run records and checks as it does the LM's.
"""

from __future__ import annotations

import inspect
from collections import OrderedDict
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch
from gymnasium import spaces
from gymnasium.vector import VectorWrapper
from gymnasium.vector.utils import batch_space
from torch import nn

from langbench.env.vector import LanguageRearrangementVectorEnv
from langbench.env.vector_camera import FrameKey, VectorCamera
from langbench.errors import LangbenchError
from langbench.learn.llarp import HF, tensors_digest

IMAGE = "image"  # the observation key of a frame's embedding
DEFAULT_SIZE = 128  # the camera's side when the model's processor and config name none
FRAME_CACHE = 16_384  # frame embeddings kept (a few KB each)


def check_image_encoder(name: str | None) -> str:
    """`name` itself when it is hf:PATH; a one-line error otherwise."""
    usage = "use --image-encoder hf:PATH (a local pretrained vision model, frozen: a ViT, CLIP or SigLIP vision, DINOv2)"
    if name is None:
        raise LangbenchError(f"--observation image needs the camera's encoder: {usage}")
    if name.startswith(HF) and len(name) > len(HF):
        return name
    raise LangbenchError(f"--image-encoder {name!r}: {usage}")


def image_space(width: int) -> spaces.Box:
    return spaces.Box(-np.inf, np.inf, (width,), np.float32)


class ImageEncoder:
    """A frozen local vision model and its image processor: frames in, embeddings [n, width] out (see the module docstring)."""

    def __init__(self, name: str, device: str = "cpu") -> None:
        from transformers import AutoImageProcessor, AutoModel
        from transformers.utils import logging as hf_logging

        self.name, path = check_image_encoder(name), name[len(HF):]
        hf_logging.set_verbosity_error()
        hf_logging.disable_progress_bar()  # loading the weights is not progress a run reports
        try:
            self.processor = AutoImageProcessor.from_pretrained(path, local_files_only=True)
            model, loading = AutoModel.from_pretrained(path, local_files_only=True, output_loading_info=True)
        except (OSError, ValueError, KeyError, TypeError) as exc:
            where = "directory" if Path(path).exists() else "local Hugging Face cache"
            raise LangbenchError(f"--image-encoder {name}: no vision model and image processor in the {where} "
                                 f"(nothing is downloaded at run time): {str(exc).splitlines()[0]}") from None
        vision = getattr(model, "vision_model", model)  # CLIP and SigLIP: the vision tower of the pair
        if "pixel_values" not in inspect.signature(vision.forward).parameters:
            raise LangbenchError(f"--image-encoder {name}: the model there ({type(vision).__name__}) takes no images")
        self.model: nn.Module = vision.to(device).eval().requires_grad_(False)
        prefix = "vision_model." if vision is not model else ""
        missing = set(loading.get("missing_keys", ()))
        self.digest = tensors_digest({k: v for k, v in self.model.state_dict().items() if k not in missing and prefix + k not in missing})
        self.size = _input_size(self.processor, vision.config)
        self.width = int(self.encode([np.zeros((self.size, self.size, 3), np.uint8)]).shape[1])

    @torch.no_grad()
    def encode(self, frames: Sequence[np.ndarray]) -> np.ndarray:
        """float32 [n, width]: each frame's mean last hidden state."""
        pixels = self.processor(images=list(frames), return_tensors="pt")["pixel_values"]
        device = next(self.model.parameters()).device
        hidden = self.model(pixel_values=pixels.to(device, next(self.model.parameters()).dtype)).last_hidden_state
        pooled = hidden.mean((2, 3)) if hidden.dim() == 4 else hidden.mean(1)  # a ConvNet's map [n, C, H, W]; a transformer's tokens
        return pooled.float().cpu().numpy()


def _input_size(processor: Any, config: Any) -> int:
    """The side the model takes: its processor's crop or resize size, else its config's image_size, else DEFAULT_SIZE."""
    crop, size = getattr(processor, "crop_size", None), getattr(processor, "size", None)
    for given in ((crop if getattr(processor, "do_center_crop", False) else None), size):
        if isinstance(given, dict):
            for key in ("height", "shortest_edge"):
                if isinstance(given.get(key), int):
                    return int(given[key])
        elif isinstance(given, int):
            return given
    return int(getattr(config, "image_size", DEFAULT_SIZE) or DEFAULT_SIZE)


class CameraObservations(VectorWrapper):  # type: ignore[type-arg]
    """The batched env with observations["image"], each copy's frame embedding, cached by frame key (the module docstring)."""

    def __init__(self, env: LanguageRearrangementVectorEnv, encoder: ImageEncoder, size: int, cache: int = FRAME_CACHE) -> None:
        super().__init__(env)
        self.encoder, self.capacity, self.actions = encoder, cache, env.actions
        self.camera = VectorCamera(env, size)
        self.single_observation_space = spaces.Dict({**env.single_observation_space.spaces, IMAGE: image_space(encoder.width)})
        self.observation_space = batch_space(self.single_observation_space, env.num_envs)
        self._embeddings: OrderedDict[FrameKey, np.ndarray] = OrderedDict()
        self.lookups = self.drawn = 0  # frames asked for, and drawn and encoded (the rest came from the cache)

    def reset(self, **kwargs: Any) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        observations, infos = self.env.reset(**kwargs)
        return self._with_images(observations), infos

    def step(self, actions: Any) -> tuple[dict[str, np.ndarray], Any, Any, Any, dict[str, Any]]:
        observations, rewards, terminated, truncated, infos = self.env.step(actions)
        return self._with_images(observations), rewards, terminated, truncated, infos

    def action_masks(self) -> np.ndarray:
        return self.env.action_masks()  # type: ignore[attr-defined, no-any-return]

    @property
    def hit_rate(self) -> float:
        """The share of frames the cache answered."""
        return 1.0 - self.drawn / self.lookups if self.lookups else 0.0

    def close(self, **kwargs: Any) -> None:
        self.camera.close()
        super().close(**kwargs)

    def _with_images(self, observations: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        keys = self.camera.update()
        fresh = list(dict.fromkeys(key for key in keys if key not in self._embeddings))
        if fresh:
            self._embeddings.update(zip(fresh, self.encoder.encode([self.camera.render(key) for key in fresh])))
        images = np.stack([self._embeddings[key] for key in keys])
        for key in keys:
            self._embeddings.move_to_end(key)
        while len(self._embeddings) > self.capacity:
            self._embeddings.popitem(last=False)
        self.lookups, self.drawn = self.lookups + len(keys), self.drawn + len(fresh)
        return {**observations, IMAGE: images}
