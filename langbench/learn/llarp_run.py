"""A LLaRP run directory: train it by PPO, checkpoint what trained, and play it as `evaluate --agent learned`.

RUN holds config.json (the spec, the LM's identity, the data, the action space), vocabulary.json,
checkpoint.safetensors and metrics.csv. The checkpoint holds only what trained (the adapters, and the
LM itself for scratch:), the optimizer and the step count, as safetensors with a JSON header: loading
it runs no code. The LM's identity is its name and a sha256 of its weights: a frozen hf: model that
is not the one the run trained with, or a scratch: LM whose saved weights do not match the digest
the checkpoint recorded, is refused in one line, as is a rerun asked for another LM. An `--observation image` run records its
frozen image encoder the same way (config.json's "image": name, sha256 of its weights, the camera's
size) and never checkpoints it; its learned agent asks the env for `rgb` frames at that size.
"""

from __future__ import annotations

import functools
import json
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import torch
from gymnasium import spaces

from langbench import __version__
from langbench.env.actions import action_space_names
from langbench.env.wrappers import ObservationEncoder, Tokenizer, Vocabulary, observer_lexicon
from langbench.errors import LangbenchError
from langbench.learn import checkpoint
from langbench.learn.llarp import LlarpPolicy, LlarpSpec, check_llm, load_llm, weights_digest
from langbench.learn.llarp_image import IMAGE, CameraObservations, ImageEncoder, check_image_encoder, image_space
from langbench.learn.llarp_ppo import METRICS, Trainer, make_optimizer, vector_env
from langbench.learn.rundir import CHECKPOINT, CONFIG, LLARP_KIND, VOCABULARY, Run, assemble, is_llarp_run
from langbench.learn.rundir import METRICS as METRICS_FILE
from langbench.world import Catalogue, load_catalogue

RUN_FORMAT = 1
DEFAULT_ENVS = 128
SAVE_EVERY = 8  # updates between checkpoints


@dataclass(frozen=True)
class LlarpSettings:
    data: Path  # the train split directory
    out: Path
    llm: str
    seed: int = 0
    steps: int = 100_000  # rounded up to whole rollouts (envs x 32 steps)
    envs: int | None = None  # copies of the batched env [default: the run's when it resumes, else DEFAULT_ENVS]
    device: str = "cpu"  # the policy's and the image encoder's; the env stays on the CPU
    image_encoder: str | None = None  # --observation image: hf:PATH of the frozen vision model
    image_size: int | None = None  # the camera's side [default: the image encoder's input size]


@dataclass
class LoadedLlarp:
    path: Path
    config: dict[str, Any]
    vocabulary: Vocabulary
    tokenizer: Tokenizer
    policy: LlarpPolicy
    meta: dict[str, Any]
    optimizer_state: dict[str, Any] | None
    image: ImageEncoder | None = None  # an --observation image run's frozen encoder


def build_llarp_policy(spec: LlarpSpec, vocabulary: Vocabulary, catalogue: Catalogue, image_width: int = 0) -> tuple[LlarpPolicy, Tokenizer]:
    """A LLaRP policy (fresh adapters and, for scratch:, a fresh LM from torch's global generator) and its instruction tokenizer;
    `image_width` > 0 adds a frame embedding of that width to the observation encoder's inputs."""
    lm, hf_tokenizer = load_llm(spec.llm, vocabulary.size, spec.instruction_length)
    tokenizer: Tokenizer = hf_tokenizer or vocabulary
    encoder = ObservationEncoder(catalogue, vocabulary, tokenizer, spec.instruction_length, spec.feedback_length)
    space = spaces.Dict({**encoder.space.spaces, IMAGE: image_space(image_width)}) if image_width else encoder.space
    policy = LlarpPolicy(spec, lm, space, len(encoder.actions), hf_tokenizer.pad_id if hf_tokenizer else 0)
    policy.train(False)
    return policy, tokenizer


def load_llarp(path: Path, catalogue: Catalogue | None = None) -> LoadedLlarp:
    """A LLaRP run as its last checkpoint left it; refuses another version, action space, LM or image encoder in one line."""
    catalogue = catalogue or load_catalogue()
    try:
        config = json.loads((path / CONFIG).read_text(encoding="utf-8"))
        vocabulary = Vocabulary.from_json(json.loads((path / VOCABULARY).read_text(encoding="utf-8")))
        spec = LlarpSpec(**config["spec"])
    except FileNotFoundError as exc:
        raise LangbenchError(f"not a LLaRP run directory (no {Path(exc.filename).name})", path) from None
    except (ValueError, KeyError, TypeError) as exc:
        raise LangbenchError(f"{CONFIG} or {VOCABULARY} is not a LLaRP run's ({type(exc).__name__}: {exc})", path) from None
    if config.get("format") != RUN_FORMAT or config.get("version") != __version__:
        raise LangbenchError(f"checkpoint written by langbench {config.get('version')} (LLaRP run format {config.get('format')}); "
                             f"this is langbench {__version__} (format {RUN_FORMAT}): train it again", path / CONFIG)
    if tuple(config["action_names"]) != tuple(action_space_names(catalogue)):
        raise LangbenchError("checkpoint trained for another action space", path / CONFIG)
    state = checkpoint.read(path / CHECKPOINT)  # learn/checkpoint.py: safetensors and JSON, no code runs
    trained, optimizer = state.get("policy"), state.get("optimizer")
    if not isinstance(trained, dict) or not all(isinstance(v, torch.Tensor) for v in trained.values()) or not isinstance(optimizer, (dict, type(None))):
        raise LangbenchError("not a LLaRP checkpoint (its policy or optimizer is not a state dict)", path / CHECKPOINT)
    meta = {key: value for key, value in state.items() if key not in ("policy", "optimizer")}
    image = ImageEncoder(spec.image_encoder) if spec.image_encoder else None
    if image is not None and image.digest != config["image"]["digest"]:
        raise LangbenchError(f"the image encoder at {spec.image_encoder} is not the one this run trained with (weights sha256 "
                             f"{image.digest[:12]}, the run's {config['image']['digest'][:12]})", path / CONFIG)
    policy, tokenizer = build_llarp_policy(spec, vocabulary, catalogue, image.width if image else 0)
    lm = config["lm"]
    if spec.frozen:
        found = weights_digest(policy.lm)
        if found != lm["digest"]:
            raise LangbenchError(f"the LM at {spec.llm} is not the one this run trained with (weights sha256 {found[:12]}, "
                                 f"the run's {lm['digest'][:12]})", path / CONFIG)
    missing, unexpected = policy.load_state_dict(trained, strict=False)
    if unexpected or [key for key in missing if not (spec.frozen and key.startswith("lm."))]:
        raise LangbenchError(f"the checkpoint does not fit the policy {CONFIG} describes ({(unexpected or missing)[0]})", path / CHECKPOINT)
    if not spec.frozen and weights_digest(policy.lm) != meta.get("lm_digest"):
        raise LangbenchError("the checkpoint's LM weights are not the ones it recorded (sha256 differs)", path / CHECKPOINT)
    return LoadedLlarp(path, config, vocabulary, tokenizer, policy, meta, optimizer, image)


def _state(policy: LlarpPolicy, optimizer: torch.optim.Optimizer, done: int) -> dict[str, Any]:
    """What a checkpoint holds: the trained weights, the optimizer, the step count and the LM's digest."""
    return {"policy": policy.trained_state(), "optimizer": optimizer.state_dict(), "done": done, "lm_digest": weights_digest(policy.lm)}


def _save(run: LoadedLlarp, optimizer: torch.optim.Optimizer, done: int) -> None:
    checkpoint.write(run.path / CHECKPOINT, _state(run.policy, optimizer, done))


def _create(settings: LlarpSettings, episodes: Sequence[Any], catalogue: Catalogue) -> Path:
    """A complete run at step 0 (config, vocabulary, checkpoint, empty metrics), assembled aside and renamed in."""
    vocabulary = Vocabulary.build((episode.instruction for episode in episodes), observer_lexicon(catalogue))
    image = ImageEncoder(settings.image_encoder) if settings.image_encoder else None
    spec = LlarpSpec(settings.llm, instruction_length=64 if settings.llm.startswith("hf:") else 32,  # subword tokens run longer than words
                     image_encoder=settings.image_encoder, image_size=(settings.image_size or image.size) if image else None)
    torch.manual_seed(settings.seed)
    policy, _ = build_llarp_policy(spec, vocabulary, catalogue, image.width if image else 0)
    recorded = {"image": {"name": image.name, "digest": image.digest, "size": spec.image_size}} if image else {}
    config = {"policy": LLARP_KIND, "algo": "ppo", "seed": settings.seed, "data": str(settings.data.resolve()), "episodes": len(episodes),
              "envs": settings.envs, "spec": spec.to_json(), "lm": {"name": settings.llm, "digest": weights_digest(policy.lm)}, **recorded,
              "action_names": list(action_space_names(catalogue)), "version": __version__, "format": RUN_FORMAT}
    assemble(settings.out, {CONFIG: (json.dumps(config, indent=2) + "\n").encode("utf-8"),
                            VOCABULARY: (json.dumps(vocabulary.to_json()) + "\n").encode("utf-8"),
                            CHECKPOINT: checkpoint.encode(_state(policy, make_optimizer(policy), 0)),
                            METRICS_FILE: (",".join(METRICS) + "\n").encode("utf-8")})
    return settings.out


def train_llarp(settings: LlarpSettings, episodes: Sequence[Any], progress: Any = None,
                until: Callable[[Mapping[str, float]], bool] | None = None) -> list[dict[str, str]]:
    """Train (or resume) the LLaRP run at settings.out to settings.steps env steps, or until `until(metrics)` says so
    after an update (a wall-clock budget: the run is checkpointed there); its metrics rows."""
    check_llm(settings.llm)
    if settings.image_encoder is not None:
        check_image_encoder(settings.image_encoder)
    if settings.device != "cpu" and not torch.cuda.is_available():
        raise LangbenchError(f"--device {settings.device}: torch sees no GPU here (torch {torch.__version__})")
    catalogue = load_catalogue()
    if (settings.out / CONFIG).is_file():
        if not is_llarp_run(settings.out):
            raise LangbenchError("this run is not a LLaRP run: choose a new --out", settings.out)
        config = json.loads((settings.out / CONFIG).read_text(encoding="utf-8"))
        settings = replace(settings, envs=config["envs"] if settings.envs is None else settings.envs)
        image = config["spec"].get("image_encoder")
        ours = {"llm": settings.llm, "observation": "image" if settings.image_encoder else "text", "image_encoder": settings.image_encoder,
                "seed": settings.seed, "data": str(settings.data.resolve()), "episodes": len(episodes), "envs": settings.envs}
        theirs = {"llm": config["lm"]["name"], "observation": "image" if image else "text", "image_encoder": image,
                  **{key: config[key] for key in ("seed", "data", "episodes", "envs")}}
        if settings.image_size is not None:
            ours["image_size"], theirs["image_size"] = settings.image_size, config["spec"].get("image_size")
        if ours != theirs:
            field = next(key for key in ours if ours[key] != theirs[key])
            what = {"llm": "LM", "image_encoder": "image encoder", "image_size": "image size"}.get(field, field)
            raise LangbenchError(f"this run was trained with another {what} ({theirs[field]!r}, not {ours[field]!r}): "
                                 "choose a new --out to train afresh", settings.out)
    else:
        settings = replace(settings, envs=DEFAULT_ENVS if settings.envs is None else settings.envs)
        _create(settings, episodes, catalogue)  # builds the policy (refusing a missing model) before writing anything
    run = load_llarp(settings.out, catalogue)
    run.policy.to(settings.device)
    if run.image is not None:
        run.image.model.to(settings.device)
    optimizer = make_optimizer(run.policy)
    if run.optimizer_state is not None and run.optimizer_state.get("state"):
        try:
            optimizer.load_state_dict(run.optimizer_state)
        except (ValueError, KeyError, TypeError, IndexError) as exc:
            raise LangbenchError(f"the checkpoint's optimizer state does not fit the policy ({type(exc).__name__})", settings.out / CHECKPOINT) from None
    done = int(run.meta.get("done", 0))
    env = vector_env(episodes, settings.envs, run.vocabulary, run.tokenizer, run.policy.spec, catalogue)
    if run.image is not None:
        env = CameraObservations(env, run.image, run.policy.spec.image_size)  # type: ignore[assignment]
    trainer = Trainer(env, run.policy, optimizer, settings.seed + done, timesteps=done)
    log = Run(settings.out, None, run.vocabulary)  # type: ignore[arg-type]  # a run directory's metrics.csv, written as every run's
    rows: list[dict[str, Any]] = []
    stop = False
    while trainer.timesteps < settings.steps and not stop:
        rows.append(trainer.iterate())
        stop = bool(until and until(rows[-1]))
        if trainer.updates % SAVE_EVERY == 0 or trainer.timesteps >= settings.steps or stop:
            log.record(rows, METRICS)
            _save(run, optimizer, trainer.timesteps)
            rows = []
        if progress:
            progress("llarp ppo env steps", trainer.timesteps, settings.steps)
    env.close()
    return log.metrics()


class LlarpAgent:
    """Plays a LLaRP run: the cached step, one position per skill, the cache cleared at each episode's start; an image run's
    frames (the env's `rgb`, at the run's size) go through its frozen encoder."""

    def __init__(self, action_names: Sequence[str], rng: np.random.Generator, *, loaded: LoadedLlarp, catalogue: Catalogue,
                 greedy: bool = True) -> None:
        if tuple(action_names) != tuple(loaded.config["action_names"]):
            raise LangbenchError("the env's action space differs from the one the checkpoint was trained for", loaded.path)
        self.loaded, self.greedy, self.rng = loaded, greedy, rng
        spec = loaded.policy.spec
        self.encoder = ObservationEncoder(catalogue, loaded.vocabulary, loaded.tokenizer, spec.instruction_length, spec.feedback_length)
        self.state = loaded.policy.initial_state(1)
        self.start = True

    def reset(self, observation: Mapping[str, Any], info: Mapping[str, Any]) -> None:
        self.encoder.reset()
        self.start = True

    def act(self, observation: Mapping[str, Any]) -> int:
        arrays = {key: torch.as_tensor(np.asarray(value))[None] for key, value in self.encoder.encode(observation).items()}
        if self.loaded.image is not None:
            if "rgb" not in observation:
                raise LangbenchError("this LLaRP run reads camera frames: play it in an env made with rgb=True", self.loaded.path)
            arrays[IMAGE] = torch.as_tensor(self.loaded.image.encode([observation["rgb"]]))
        mask = torch.as_tensor(self.encoder.action_mask(observation))[None]
        logits, _, self.state = self.loaded.policy.step(arrays, self.state, torch.tensor([self.start]), mask)
        self.start = False
        row = logits[0].double().numpy()
        if self.greedy:
            action = int(row.argmax())
        else:
            probs = np.exp(row - row.max())
            action = int(self.rng.choice(len(probs), p=probs / probs.sum()))
        self.encoder.record(action)
        return action


def llarp_agent_factory(path: Path, greedy: bool = True) -> Any:
    """An agent factory (action_names, rng) -> LlarpAgent over the run at `path`; torch on one thread, as in training.
    An image run's factory says the camera size its env must draw (`rgb_size`, runs/agents.py's `camera_size`)."""
    torch.set_num_threads(1)
    catalogue = load_catalogue()
    loaded = load_llarp(path, catalogue)
    factory = functools.partial(LlarpAgent, loaded=loaded, catalogue=catalogue, greedy=greedy)
    if loaded.image is not None:
        factory.rgb_size = loaded.policy.spec.image_size  # type: ignore[attr-defined]
    return factory
