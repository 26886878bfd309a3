"""`langbench train`: open or create the run directory, then run BC, DAgger or PPO to its budget, checkpointing as it goes.

Everything that can refuse the input (no train split, an unknown or unreachable text encoder, an
--init run of another version or action space, an --out that holds something else or lies under a
file) is checked before the run directory exists, so a refused command leaves nothing behind; a
second train into the same --out while one runs is refused by a lock beside it. Rerunning the same
command resumes from the last checkpoint; a run asked for other settings is refused.
"""

from __future__ import annotations

import enum
import os
from collections.abc import Callable
from contextlib import AbstractContextManager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from gymnasium import spaces

from langbench.env.actions import action_space_names
from langbench.env.dataset import EpisodeStore
from langbench.env.wrappers import Vocabulary, observer_lexicon
from langbench.errors import LangbenchError
from langbench.episodes.reader import dataset_splits
from langbench.files import writer_lock
from langbench.learn import bc, dagger, ppo
from langbench.learn.agent import load_policy, observation_encoder
from langbench.learn.encoders import SCRATCH, check_encoder_name
from langbench.learn.policy import PolicySpec, build_policy
from langbench.learn.replay import Steps, replayed_steps
from langbench.learn.rundir import Run, RunConfig
from langbench.world import load_catalogue

DAGGER_STEPS = "dagger-steps.npz"
DAGGER_METRICS = ("round", "loss", "accuracy", "samples", "labelled", "learner_success", "seconds")

Progress = Callable[[str, int, int], None]  # (phase, done, total)


class Algo(str, enum.Enum):
    BC = "bc"
    DAGGER = "dagger"
    PPO = "ppo"


DEFAULT_EPOCHS = {Algo.BC: 8, Algo.DAGGER: 4, Algo.PPO: 0}  # BC epochs; DAgger rounds (round 0 is BC)
DEFAULT_STEPS = {Algo.BC: 0, Algo.DAGGER: 2_000, Algo.PPO: 100_000}  # DAgger: labelled learner steps per round; PPO: env steps
DAGGER_PASSES = 2  # epochs over the aggregate per DAgger round
LLARP = "llarp"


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
    text_encoder: str = SCRATCH
    cache: Path | None = None  # the replayed-step cache [default: ~/.cache/langbench/replay]
    workers: int = 1
    envs: int | None = None  # ppo: copies of the batched env [default: the run's, else PPOSettings.envs]
    device: str = "auto"  # ppo: where the policy runs (the env stays on the CPU)
    tensorboard: Path | None = None  # ppo: a TensorBoard log directory for stable-baselines3's writer
    policy: str = "default"  # or "llarp" (learn/llarp_run.py), which needs `llm`
    llm: str | None = None

    @property
    def epoch_budget(self) -> int:
        return self.epochs if self.epochs is not None else DEFAULT_EPOCHS[self.algo]

    @property
    def step_budget(self) -> int:
        return self.steps if self.steps is not None else DEFAULT_STEPS[self.algo]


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
    check_encoder_name(settings.text_encoder)
    if settings.algo is Algo.PPO:
        ppo.check_outputs(settings.device, settings.tensorboard)
    split = train_split(settings.data)
    catalogue = load_catalogue()
    names = tuple(action_space_names(catalogue))
    init = Run.open(settings.init, names) if settings.init else None
    if init and settings.text_encoder not in (SCRATCH, init.config.policy.text_encoder):
        raise LangbenchError(f"--text-encoder {settings.text_encoder}: the --init run uses {init.config.policy.text_encoder}", settings.init)
    resuming = _existing_run(settings.out)
    existing = Run.open(settings.out, names) if resuming else None
    on_replay = (lambda done, total: progress("replay", done, total)) if progress else None
    steps = replayed_steps(split, settings.episodes, settings.cache or default_cache(), settings.workers, on_replay)
    episodes = int(steps.episode.max()) + 1 if len(steps) else 0
    spec = init.config.policy if init else PolicySpec(text_encoder=settings.text_encoder)
    config = RunConfig(settings.algo.value, settings.seed, str(split.resolve()), episodes, spec, names,
                       str(settings.init.resolve()) if settings.init else None, ppo=_ppo_settings(settings, existing))
    if existing is not None:
        if existing.config.identity() != config.identity():
            theirs, ours = _flat(existing.config.identity()), _flat(config.identity())
            field = next(key for key in ours if ours[key] != theirs.get(key))
            raise LangbenchError(f"this run was trained with another {field} ({theirs.get(field)!r}, not {ours[field]!r}): "
                                 "choose a new --out to train afresh", settings.out)
        run = existing
    else:
        run = _create(settings, config, steps, init, catalogue)
    loaded = load_policy(run.path, catalogue)
    state = run.checkpoint()
    if state.get("optimizer") is not None and state.get("algo") == settings.algo.value:
        loaded.policy.optimizer.load_state_dict(state["optimizer"])
    trainer = {Algo.BC: _train_bc, Algo.DAGGER: _train_dagger, Algo.PPO: _train_ppo}[settings.algo]
    trainer(settings, run, loaded, steps, state, split, catalogue, progress)
    return TrainResult(run.path, existing is not None, run.metrics())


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
    if settings.algo is not Algo.PPO:
        raise LangbenchError(f"--policy llarp trains by PPO: use --algo ppo, not {settings.algo.value}")
    if settings.init is not None or settings.text_encoder != SCRATCH or settings.epochs is not None:
        raise LangbenchError("--policy llarp takes neither --init, --text-encoder nor --epochs (the LM reads the instruction)")
    split = train_split(settings.data)
    resumed = _existing_run(settings.out)
    episodes = first_episodes(split, settings.episodes) if settings.episodes else EpisodeStore([split])
    metrics = train_llarp(LlarpSettings(split, settings.out, llm, settings.seed, settings.step_budget,
                                        device=ppo.device_for(settings.device)), episodes, progress)
    return TrainResult(settings.out, resumed, metrics)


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
    policy = build_policy(config.policy, encoder.space, spaces.Discrete(len(encoder.actions)))
    if weights is not None:
        policy.load_state_dict(weights)
    header = {Algo.BC: bc.EPOCH_METRICS, Algo.DAGGER: DAGGER_METRICS, Algo.PPO: ppo.PPO_METRICS}[settings.algo]
    return Run.create(settings.out, config, vocabulary, {"algo": settings.algo.value, "policy": policy.state_dict(), "optimizer": None,
                                                         "done": 0}, header)


def _save(run: Run, algo: Algo, policy: Any, done: int, **extra: Any) -> None:
    run.save_checkpoint({"algo": algo.value, "policy": policy.state_dict(), "optimizer": policy.optimizer.state_dict(), "done": done, **extra})


def _train_bc(settings: TrainSettings, run: Run, loaded: Any, steps: Steps, state: dict[str, Any], split: Path, catalogue: Any,
              progress: Progress | None) -> None:
    data = bc.step_tensors(steps, loaded.encoder)
    total, done = settings.epoch_budget, int(state["done"])
    for epoch in range(done, total):
        seen = [0]

        def on_batch(rows: int) -> None:
            seen[0] += rows
            if progress:
                progress(f"bc epoch {epoch + 1}/{total}", seen[0], len(data))

        metrics = bc.train_epoch(loaded.policy, data, settings.seed, epoch, on_batch)
        run.record([{**metrics, "epoch": epoch + 1}], bc.EPOCH_METRICS)
        _save(run, Algo.BC, loaded.policy, epoch + 1)


def _train_dagger(settings: TrainSettings, run: Run, loaded: Any, steps: Steps, state: dict[str, Any], split: Path, catalogue: Any,
                  progress: Progress | None) -> None:
    rounds, done = settings.epoch_budget, int(state["done"])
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
                    progress(f"dagger round {round_number}/{rounds - 1}: labelling", counted[0], settings.step_budget)

            new, success = dagger.learner_rollouts(loaded.policy, loaded.encoder, episodes, catalogue, settings.step_budget, rng, on_step)
            labelled = len(new)
            aggregate = Steps.concat([aggregate, new])
        data = bc.step_tensors(aggregate, loaded.encoder)
        losses = [bc.train_epoch(loaded.policy, data, settings.seed, round_number * DAGGER_PASSES + p) for p in range(DAGGER_PASSES)]
        aggregate.save(run.path / DAGGER_STEPS)
        run.record([{"round": round_number, "loss": losses[-1]["loss"], "accuracy": losses[-1]["accuracy"], "samples": len(aggregate),
                     "labelled": labelled, "learner_success": success, "seconds": sum(m["seconds"] for m in losses)}], DAGGER_METRICS)
        _save(run, Algo.DAGGER, loaded.policy, round_number + 1, aggregate=len(aggregate))
        if progress:
            progress("dagger rounds", round_number + 1, rounds)


def _train_ppo(settings: TrainSettings, run: Run, loaded: Any, steps: Steps, state: dict[str, Any], split: Path, catalogue: Any,
               progress: Progress | None) -> None:
    episodes = first_episodes(split, run.config.episodes)
    hyper = ppo.PPOSettings.from_json(run.config.ppo or {})
    model = ppo.make_model(run.config.policy, hyper, run.vocabulary, episodes, catalogue, settings.seed, ppo.device_for(settings.device),
                           settings.tensorboard)
    ppo.load_into(model, state)
    if state.get("resume") is not None:
        ppo.restore(model, state["resume"], int(state["done"]))
    while model.num_timesteps < settings.step_budget:
        metrics = ppo.train_chunk(model, min(hyper.chunk, settings.step_budget - model.num_timesteps))
        run.record([metrics], ppo.PPO_METRICS)
        _save(run, Algo.PPO, model.policy, model.num_timesteps, resume=ppo.resume_state(model))
        if progress:
            progress("ppo env steps", model.num_timesteps, settings.step_budget)
