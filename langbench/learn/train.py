"""`langbench train`: open or create the run directory, then run BC, DAgger or PPO to its budget, checkpointing as it goes.

Everything that can refuse the input (no train split, an unknown or unreachable text encoder, an
--init run of another version or action space, an --out that holds something else or lies under a
file) is checked before the run directory exists, so a refused command leaves nothing behind; a
second train into the same --out while one runs is refused by a lock beside it. Rerunning the same
command resumes from the last checkpoint; a run asked for other settings is refused.
"""

from __future__ import annotations

import enum
import json
import math
import os
from collections.abc import Callable
from contextlib import AbstractContextManager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from langbench.env.actions import action_space_names
from langbench.env.dataset import EpisodeStore
from langbench.env.wrappers import Vocabulary, observer_lexicon
from langbench.errors import LangbenchError
from langbench.episodes.reader import dataset_splits
from langbench.files import writer_lock
from langbench.learn import bc, dagger, ppo
from langbench.learn.agent import build_policy, load_policy, observation_encoder
from langbench.learn.encoders import BAG, SCRATCH, check_encoder_name
from langbench.learn.policy import PolicySpec
from langbench.learn.ppo_episode import EpisodeTrainer
from langbench.learn.recurrent import EpisodePolicy
from langbench.learn.replay import Steps, replayed_steps
from langbench.learn.rundir import CONFIG, Run, RunConfig
from langbench.learn.schedule import Hyperparameters
from langbench.world import load_catalogue

DAGGER_STEPS = "dagger-steps.npz"
DAGGER_METRICS = ("round", "loss", "accuracy", "samples", "labelled", "learner_success", "seconds")

Progress = Callable[[str, int, int], None]  # (phase, done, total)


class Algo(str, enum.Enum):
    BC = "bc"
    DAGGER = "dagger"
    PPO = "ppo"


PPO_STEPS = 100_000  # PPO's default env steps (its other settings live in learn.ppo)
PPO_POLICY = "bag"  # learn/ppo_policy.py
LLARP = "llarp"
EPISODE_POLICIES = ("recurrent", "feedforward")


@dataclass(frozen=True)
class TrainSettings:
    algo: Algo
    data: Path
    out: Path
    seed: int = 0
    episodes: int | None = None  # the train split's first N episodes [default: all]
    epochs: int | None = None
    steps: int | None = None
    init: Path | None = None
    text_encoder: str | None = None  # [default: bag for bc and dagger, scratch for ppo's sb3 policy]
    cache: Path | None = None  # the replayed-step cache [default: ~/.cache/langbench/replay]
    workers: int = 1
    policy: str | None = None  # bc, dagger: the episode policy (recurrent, the default, or feedforward); ppo: the bag policy, the episode policy, or llarp
    memory: bool = True  # bc, dagger, ppo with the episode policy: feed the policy its memory of the episode (learn.memory)
    mentions: bool | None = None  # bc, dagger, ppo with the episode policy: the pointer features of learn.mentions (None: with the bag encoder)
    detours: bool = True  # bc, dagger: also train on the plans replayed with detours (learn.replay)
    envs: int | None = None  # ppo: copies of the batched env [default: the run's, else PPOSettings.envs]
    device: str = "auto"  # ppo: where the policy runs (the env stays on the CPU)
    tensorboard: Path | None = None  # ppo: a TensorBoard log directory (torch's SummaryWriter)
    llm: str | None = None  # --policy llarp: its language model (learn/llarp.py)
    observation: str = "text"  # --policy llarp: text (the symbolic view and the feedback line), or image (also the camera)
    image_encoder: str | None = None  # --observation image: the frozen vision model (learn/llarp_image.py)
    image_size: int | None = None  # --observation image: the camera's side [default: the image encoder's input size]

    def hyperparameters(self) -> Hyperparameters:
        """The defaults with this command's budgets (one-line errors for a budget below 1)."""
        if self.algo is Algo.BC:
            return Hyperparameters(epochs=self.epochs, detours=self.detours)
        if self.algo is Algo.DAGGER:
            defaults = Hyperparameters()
            return Hyperparameters(dagger_rounds=defaults.dagger_rounds if self.epochs is None else self.epochs,
                                   dagger_steps=defaults.dagger_steps if self.steps is None else self.steps, detours=self.detours)
        return Hyperparameters()

    @property
    def ppo_steps(self) -> int:
        return self.steps if self.steps is not None else PPO_STEPS


@dataclass(frozen=True)
class TrainResult:
    run: Path
    resumed: bool
    metrics: list[dict[str, str]]


def default_cache() -> Path:
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "langbench" / "replay"


def train_split(data: Path) -> Path:
    splits = dataset_splits(data)
    if "train" not in splits:
        raise LangbenchError(f"no train split here (it holds {', '.join(splits) or 'no split'}): train reads the train split", data)
    return splits["train"]


def first_episodes(split: Path, count: int) -> EpisodeStore:
    """The first `count` episodes of the train split, the ones a run on N episodes trains on; parsed on access."""
    return EpisodeStore([split], limit=count)


def _existing_run(out: Path) -> bool:
    if not out.exists():
        return False
    if (out / "config.json").is_file():
        return True
    if out.is_dir() and not any(out.iterdir()):
        return False
    raise LangbenchError("exists and is not a run directory: choose a new --out", out)


def train(settings: TrainSettings, progress: Progress | None = None) -> TrainResult:
    """Train (or resume) the run at settings.out, one train at a time; see the module docstring for what is refused
    before anything is written."""
    with _run_lock(settings.out):
        return _train(settings, progress)


def _run_lock(out: Path) -> AbstractContextManager[None]:
    """The lock beside --out that keeps a second train out of the run while one writes it (generate's lock, files.writer_lock)."""
    out = out.absolute()
    above = next((parent for parent in out.parents if parent.exists()), None)
    if above is not None and not above.is_dir():
        raise LangbenchError(f"is under {above}, which is not a directory: choose another --out", out)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise LangbenchError(f"cannot create the directory of --out ({exc.strerror})", out) from None
    return writer_lock(out.parent / f".{out.name}.lock", "train")


def _train(settings: TrainSettings, progress: Progress | None) -> TrainResult:
    torch.set_num_threads(1)  # results do not depend on the core count; a busy machine's spare cores replay the data
    if settings.policy == LLARP or settings.llm is not None:
        return _train_llarp(settings, progress)
    if settings.observation != "text" or settings.image_encoder is not None or settings.image_size is not None:
        raise LangbenchError("--observation image, --image-encoder and --image-size go with --policy llarp only")
    if settings.text_encoder is not None:
        check_encoder_name(settings.text_encoder)
    if settings.algo is Algo.PPO:
        ppo.check_outputs(settings.device, settings.tensorboard)
    hyper = settings.hyperparameters()
    split = train_split(settings.data)
    catalogue = load_catalogue()
    names = tuple(action_space_names(catalogue))
    init = Run.open(settings.init, names) if settings.init else None
    if init and settings.text_encoder not in (None, init.config.policy.text_encoder):
        raise LangbenchError(f"--text-encoder {settings.text_encoder}: the --init run uses {init.config.policy.text_encoder}", settings.init)
    if init:
        _check_init(settings, init.config.policy.architecture)
    resuming = _existing_run(settings.out)
    existing = Run.open(settings.out, names) if resuming else None
    on_replay = (lambda done, total: progress("replay", done, total)) if progress else None
    detours = hyper.detours and settings.algo is not Algo.PPO
    steps = replayed_steps(split, settings.episodes, settings.cache or default_cache(), settings.workers, on_replay, detours)
    episodes = (int(steps.episode.max()) + 1) // (2 if detours else 1) if len(steps) else 0  # the detoured copies are not more episodes
    spec = init.config.policy if init else _spec(settings)
    if settings.algo is Algo.PPO and spec.architecture in EPISODE_POLICIES and settings.device == "cuda":
        raise LangbenchError("--device cuda: ppo trains the episode policy on the CPU (its memory of the episode is computed there)")
    config = RunConfig(settings.algo.value, settings.seed, str(split.resolve()), episodes, spec, names,
                       str(settings.init.resolve()) if settings.init else None, hyper, ppo=_ppo_settings(settings, existing))
    if existing is not None:
        if existing.config.identity() != config.identity():
            theirs, ours = _flat(existing.config.identity()), _flat(config.identity())
            field = next(key for key in ours if ours[key] != theirs.get(key))
            raise LangbenchError(f"this run was trained with another {field} ({theirs.get(field)!r}, not {ours[field]!r}): "
                                 "choose a new --out to train afresh", settings.out)
        run = Run(existing.path, config, existing.vocabulary)
        run.write_file(CONFIG, (json.dumps(config.to_json(), indent=2) + "\n").encode("utf-8"))  # this command's budgets
    else:
        run = _create(settings, config, steps, init, catalogue)
    loaded = load_policy(run.path, catalogue)
    state = run.checkpoint()
    if state.get("optimizer") is not None and state.get("algo") == settings.algo.value and settings.algo is not Algo.PPO:  # PPO's: learn.ppo
        loaded.policy.optimizer.load_state_dict(state["optimizer"])
    trainer = {Algo.BC: _train_bc, Algo.DAGGER: _train_dagger, Algo.PPO: _train_ppo}[settings.algo]
    trainer(settings, run, loaded, steps, state, split, catalogue, progress)
    return TrainResult(run.path, existing is not None, run.metrics())


def _check_init(settings: TrainSettings, architecture: str) -> None:
    """--init's policy must be the one this command trains: the episode policy for bc and dagger; for ppo, --policy's (if given)."""
    if settings.algo is Algo.PPO:
        wanted = settings.policy or architecture
        fits = wanted == architecture and (architecture == PPO_POLICY or architecture in EPISODE_POLICIES)
        trains = f"--policy {settings.policy}" if settings.policy else "its bag-of-words policy or the episode policy"
    else:
        fits, trains = architecture in EPISODE_POLICIES, "the episode policy"
    if not fits:
        raise LangbenchError(f"--init: this run's policy is {architecture}, and {settings.algo.value} trains {trains}", settings.init)


def _spec(settings: TrainSettings) -> PolicySpec:
    if settings.algo is Algo.PPO and settings.policy in (None, PPO_POLICY):
        return PolicySpec(architecture=PPO_POLICY, memory=False, text_encoder=settings.text_encoder or SCRATCH)
    architecture = settings.policy or EPISODE_POLICIES[0]
    if architecture not in EPISODE_POLICIES:
        raise LangbenchError(f"--policy {architecture}: {settings.algo.value} trains a recurrent or feedforward episode policy")
    encoder = settings.text_encoder or BAG
    mentions = settings.mentions if settings.mentions is not None else encoder == BAG
    return PolicySpec(architecture=architecture, memory=settings.memory, mentions=mentions, text_encoder=encoder)


def _flat(identity: dict[str, Any]) -> dict[str, Any]:
    """A run's identity with the PPO settings as ppo.NAME entries, so a refusal names the one that differs."""
    return {**{key: value for key, value in identity.items() if key != "ppo"},
            **{f"ppo.{key}": value for key, value in (identity.get("ppo") or {}).items()}}


def _ppo_settings(settings: TrainSettings, existing: Run | None) -> dict[str, Any] | None:
    """A PPO run's hyperparameters: the recorded ones when it resumes, with --envs when given."""
    if settings.algo is not Algo.PPO:
        return None
    recorded = dict(existing.config.ppo or {}) if existing is not None else {}
    if settings.envs is not None:
        recorded["envs"] = settings.envs
    return ppo.PPOSettings.from_json(recorded).to_json()


def _train_llarp(settings: TrainSettings, progress: Progress | None) -> TrainResult:
    """--policy llarp: PPO on the batched env (learn/llarp_run.py); the settings it does not take are refused."""
    from langbench.learn.llarp import check_llm  # here: bc, dagger and ppo runs need neither the batched env nor numba
    from langbench.learn.llarp_run import LlarpSettings, train_llarp

    if settings.policy != LLARP:
        raise LangbenchError("--llm is the language model of --policy llarp: add --policy llarp")
    llm = check_llm(settings.llm)
    image = _image_encoder(settings)
    if settings.algo is not Algo.PPO:
        raise LangbenchError(f"--policy llarp trains by PPO: use --algo ppo, not {settings.algo.value}")
    if settings.init is not None or settings.text_encoder is not None or settings.epochs is not None:
        raise LangbenchError("--policy llarp takes neither --init, --text-encoder nor --epochs (the LM reads the instruction)")
    split = train_split(settings.data)
    resumed = _existing_run(settings.out)
    episodes = first_episodes(split, settings.episodes) if settings.episodes else EpisodeStore([split])
    metrics = train_llarp(LlarpSettings(split, settings.out, llm, settings.seed, settings.ppo_steps, envs=settings.envs, device=ppo.device_for(settings.device),
                                        image_encoder=image, image_size=settings.image_size), episodes, progress)
    return TrainResult(settings.out, resumed, metrics)


def _image_encoder(settings: TrainSettings) -> str | None:
    """--observation image's encoder (hf:PATH), None for text; the options that do not go together refused in one line."""
    from langbench.learn.llarp_image import check_image_encoder

    if settings.observation == "image":
        return check_image_encoder(settings.image_encoder)
    if settings.image_encoder is not None or settings.image_size is not None:
        given = "--image-encoder" if settings.image_encoder is not None else "--image-size"
        raise LangbenchError(f"{given} is the camera's, which only --observation image reads: add --observation image")
    return None


def _create(settings: TrainSettings, config: RunConfig, steps: Steps, init: Run | None, catalogue: Any) -> Run:
    if init is not None:
        vocabulary = init.vocabulary
        weights = init.checkpoint()["policy"]
    else:
        instructions = sorted({steps.texts[i] for i in np.unique(steps.instruction)})
        vocabulary = Vocabulary.build(instructions, observer_lexicon(catalogue))
        weights = None
    encoder = observation_encoder(config.policy, vocabulary, catalogue)
    torch.manual_seed(settings.seed)
    policy = build_policy(config.policy, encoder, catalogue)
    if weights is not None:
        policy.load_state_dict(weights)
    header = {Algo.BC: bc.EPOCH_METRICS, Algo.DAGGER: DAGGER_METRICS, Algo.PPO: ppo.PPO_METRICS}[settings.algo]
    return Run.create(settings.out, config, vocabulary, {"algo": settings.algo.value, "policy": policy.state_dict(), "optimizer": None,
                                                         "done": 0}, header)


def _save(run: Run, algo: Algo, policy: Any, done: int, **extra: Any) -> None:
    run.save_checkpoint({"algo": algo.value, "policy": policy.state_dict(), "optimizer": policy.optimizer.state_dict(), "done": done, **extra})


def _train_bc(settings: TrainSettings, run: Run, loaded: Any, steps: Steps, state: dict[str, Any], split: Path, catalogue: Any,
              progress: Progress | None) -> None:
    """Epochs over the episodes not held out, to the budget or the stopping rule (learn.schedule); resumable after each."""
    hyper = run.config.training
    data = bc.episode_tensors(steps, loaded.encoder)
    trained, checked = bc.split_held_out(run.config.episodes, len(data.length), hyper.held_out_every)
    epoch, seen, stale, since = int(state["done"]), int(state.get("samples", 0)), int(state.get("stale", 0)), int(state.get("since_best", 0))
    best, best_policy = state.get("best_loss"), state.get("best_policy")
    while not hyper.finished(epoch, seen, stale, since):
        counted = [0]

        def on_batch(rows: int) -> None:
            counted[0] += rows
            if progress:
                progress(f"bc epoch {epoch + 1}" + (f"/{hyper.epochs}" if hyper.epochs else ""), counted[0], data.samples - int(data.length[checked].sum()))

        metrics = bc.train_epoch(loaded.policy, data, trained, hyper, settings.seed, epoch, on_batch)
        held_loss, held_accuracy = bc.evaluate(loaded.policy, data, checked, hyper)
        epoch, seen = epoch + 1, seen + int(metrics["samples"])
        if best is None or held_loss < best:
            best, stale, since, best_policy = held_loss, 0, 0, {key: value.clone() for key, value in loaded.policy.state_dict().items()}
        else:
            stale, since = stale + 1, since + int(metrics["samples"])
        run.record([{**metrics, "epoch": epoch, "held_out_loss": held_loss, "held_out_accuracy": held_accuracy}], bc.EPOCH_METRICS)
        if hyper.epochs is None and hyper.finished(epoch, seen, stale, since):
            loaded.policy.load_state_dict(best_policy)  # stopped by the rule: the best held-out epoch's weights
        _save(run, Algo.BC, loaded.policy, epoch, samples=seen, stale=stale, since_best=since,
              best_loss=None if best is None or math.isnan(best) else best, best_policy=best_policy)


def _train_dagger(settings: TrainSettings, run: Run, loaded: Any, steps: Steps, state: dict[str, Any], split: Path, catalogue: Any,
                  progress: Progress | None) -> None:
    hyper = run.config.training
    rounds, done = hyper.dagger_rounds, int(state["done"])
    aggregate = Steps.load(run.path / DAGGER_STEPS).rows(slice(0, int(state["aggregate"]))) if done else steps
    episodes = first_episodes(split, run.config.episodes)
    rng = np.random.default_rng([settings.seed, done])
    for round_number in range(done, rounds):
        labelled, success = 0, float("nan")
        if round_number:
            counted = [0]

            def on_step(count: int) -> None:
                counted[0] += count
                if progress:
                    progress(f"dagger round {round_number}/{rounds - 1}: labelling", counted[0], hyper.dagger_steps)

            first = int(aggregate.episode.max()) + 1
            new, success = dagger.learner_rollouts(loaded.policy, loaded.encoder, episodes, catalogue, hyper.dagger_steps, first, rng, on_step)
            labelled = len(new)
            aggregate = Steps.concat([aggregate, new])
        data = bc.episode_tensors(aggregate, loaded.encoder)
        everything = torch.arange(len(data.length))
        losses = [bc.train_epoch(loaded.policy, data, everything, hyper, settings.seed, round_number * hyper.dagger_epochs + p)
                  for p in range(hyper.dagger_epochs)]
        aggregate.save(run.path / DAGGER_STEPS)
        run.record([{"round": round_number, "loss": losses[-1]["loss"], "accuracy": losses[-1]["accuracy"], "samples": len(aggregate),
                     "labelled": labelled, "learner_success": success, "seconds": sum(m["seconds"] for m in losses)}], DAGGER_METRICS)
        _save(run, Algo.DAGGER, loaded.policy, round_number + 1, aggregate=len(aggregate))
        if progress:
            progress("dagger rounds", round_number + 1, rounds)


def _train_ppo(settings: TrainSettings, run: Run, loaded: Any, steps: Steps, state: dict[str, Any], split: Path, catalogue: Any,
               progress: Progress | None) -> None:
    hyper = ppo.PPOSettings.from_json(run.config.ppo or {})
    env = ppo.vector_env(first_episodes(split, run.config.episodes), hyper, loaded.encoder, catalogue)
    trainer: ppo.RolloutTrainer
    if isinstance(loaded.policy, EpisodePolicy):
        trainer = EpisodeTrainer(env, loaded.policy, hyper, settings.seed)
    else:
        trainer = ppo.Trainer(env, loaded.policy, hyper, settings.seed, ppo.device_for(settings.device))
    if state.get("optimizer") is not None and state.get("algo") == Algo.PPO.value:
        trainer.optimizer.load_state_dict(state["optimizer"])
    if state.get("resume") is not None:
        trainer.restore(state["resume"], int(state["done"]))
    writer = None
    if settings.tensorboard is not None:
        from torch.utils.tensorboard import SummaryWriter  # here: it imports the tensorboard package, which only --tensorboard needs

        writer = SummaryWriter(str(settings.tensorboard / f"ppo_{run.path.name}"))
    try:
        while trainer.timesteps < settings.ppo_steps:
            metrics = ppo.train_chunk(trainer, min(hyper.chunk, settings.ppo_steps - trainer.timesteps), writer=writer)
            run.record([metrics], ppo.PPO_METRICS)
            run.save_checkpoint({"algo": Algo.PPO.value, "policy": trainer.policy.state_dict(), "optimizer": trainer.optimizer.state_dict(),
                                 "done": trainer.timesteps, "resume": trainer.resume_state()})
            if progress:
                progress("ppo env steps", trainer.timesteps, settings.ppo_steps)
    finally:
        if writer is not None:
            writer.close()
