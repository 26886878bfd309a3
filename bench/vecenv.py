"""Batched env and PPO throughput, each as a ratio to its baseline measured in the same run.

    python bench/vecenv.py [--data SPLIT] [--episodes 200] [--envs 1024] [--steps 300] [--single-steps 20000]
                           [--ppo-envs 256] [--ppo-rollouts 8] [--sb3-rollouts 2] [--skip-ppo]

Env alone, one process: masked random actions (drawn from the masks each step), observations and
masks included, copies reset when they end; the env's own calls (step, action_masks) are timed, the
random draw between them is not (the whole loop's rate is printed too). The batched env runs with
copy=False, as both trainers step it (its arrays are its own until the next step), and with copy=True.
Baseline: one TokenObservation(LanguageRearrangementEnv) stepped and timed the same way. Also: the same batched loop without numba (NUMBA_DISABLE_JIT=1, in a child
process), the measured reason the loop is compiled. Targets: >= 1,000,000 steps/s and >= 100x.
PPO end to end (collect + update, torch on one thread as `langbench train` sets it): our PPO
(learn/ppo.py, the bag policy, PPOSettings' defaults) and sb3-contrib's MaskablePPO on the batched env
(the sb3 feed-forward policy, 0.4.0's train --algo ppo) against today's trainer, MaskablePPO on a
DummyVecEnv of 8 TokenObservation envs (n_steps 128, batch 256, 4 epochs). Targets: >= 25,000 env
steps/s and >= 25x.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from langbench.env import LanguageRearrangementEnv
from langbench.env.dataset import EpisodeStore
from langbench.env.vector import LanguageRearrangementVectorEnv
from langbench.env.wrappers import TokenObservation, Vocabulary, observer_lexicon
from langbench.episodes.splits import load_splits
from langbench.pipeline.generate import GenerateSettings, generate_split
from langbench.world import load_catalogue

ENV_TARGET, ENV_RATIO = 1_000_000.0, 100.0
PPO_TARGET, PPO_RATIO = 25_000.0, 25.0


def masked_choice(masks: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """One allowed action per row, uniformly among the row's allowed ones."""
    counts = np.cumsum(masks, axis=1)
    pick = (rng.random(len(masks)) * counts[:, -1]).astype(np.int64)
    return (counts <= pick[:, None]).sum(axis=1)


def single_rate(env: TokenObservation, steps: int, seed: int = 0) -> float:
    """Steps/s of the env's own calls (step, action_masks, reset); the random draw between them is not timed."""
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    spent = 0.0
    for _ in range(steps):
        started = time.perf_counter()
        masks = env.action_masks()
        spent += time.perf_counter() - started
        action = int(rng.choice(np.flatnonzero(masks)))
        started = time.perf_counter()
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
        spent += time.perf_counter() - started
    return steps / spent


def batched_rate(env: LanguageRearrangementVectorEnv, steps: int, seed: int = 0) -> tuple[float, float]:
    """(the env's own calls, the whole loop with the masked random draw): steps/s of every copy."""
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    for _ in range(20):  # warm: the loop compiled (or loaded from numba's cache), the first episodes drawn
        env.step(masked_choice(env.action_masks(), rng))
    spent, loop = 0.0, time.perf_counter()
    for _ in range(steps):
        started = time.perf_counter()
        masks = env.action_masks()
        spent += time.perf_counter() - started
        actions = masked_choice(masks, rng)
        started = time.perf_counter()
        env.step(actions)
        spent += time.perf_counter() - started
    return steps * env.num_envs / spent, steps * env.num_envs / (time.perf_counter() - loop)


def uncompiled_rate(data: Path, envs: int, steps: int) -> float:
    """The same batched loop as plain Python: numba's JIT disabled in a child process."""
    code = (f"import sys; sys.path.insert(0, {str(Path(__file__).parent)!r}); import vecenv as b; "
            f"from langbench.env.vector import LanguageRearrangementVectorEnv as V; "
            f"print(b.batched_rate(V({str(data)!r}, {envs}, copy=False), {steps})[0])")
    result = subprocess.run([sys.executable, "-c", code], env={**os.environ, "NUMBA_DISABLE_JIT": "1"}, capture_output=True, text=True,
                            check=True)
    return float(result.stdout.strip().splitlines()[-1])


def ppo_rates(data: Path, envs: int, rollouts: int, sb3_rollouts: int) -> tuple[float, float, float]:
    """(today's trainer, MaskablePPO on the batched env, our PPO on it): env steps/s end to end (collect + update)."""
    import torch
    from sb3_contrib import MaskablePPO
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv

    from langbench.learn import ppo
    from langbench.learn.agent import build_policy, observation_encoder
    from langbench.learn.policy import PolicySpec, policy_kwargs
    from langbench.learn.vecenv import SB3VectorEnv

    torch.set_num_threads(1)
    catalogue = load_catalogue()
    episodes = EpisodeStore([data])
    vocabulary = Vocabulary.build((e.instruction for e in episodes), observer_lexicon(catalogue))
    sb3_spec = PolicySpec(architecture="sb3", memory=False)  # what 0.4.0's train --algo ppo trained

    def single(rank: int) -> Monitor:
        env = TokenObservation(LanguageRearrangementEnv(episodes, catalogue=catalogue), vocabulary)
        env.reset(seed=rank)
        return Monitor(env)

    today = MaskablePPO("MultiInputPolicy", DummyVecEnv([lambda rank=rank: single(rank) for rank in range(8)]), n_steps=128, batch_size=256,
                        n_epochs=4, learning_rate=3e-4, ent_coef=0.01, seed=0, policy_kwargs=policy_kwargs(sb3_spec), device="cpu")
    batched = MaskablePPO("MultiInputPolicy", SB3VectorEnv(LanguageRearrangementVectorEnv(episodes, envs, vocabulary=vocabulary, catalogue=catalogue,
                                                                                          autoreset_mode="SameStep")),
                          n_steps=128, batch_size=1024, n_epochs=4, learning_rate=3e-4, ent_coef=0.01, seed=0, policy_kwargs=policy_kwargs(sb3_spec),
                          device="cpu")
    rates = []
    for model, per_rollout, count in ((today, 8 * 128, sb3_rollouts), (batched, envs * 128, sb3_rollouts)):
        model.learn(per_rollout)  # warm: the first rollout and update
        started = time.perf_counter()
        model.learn(per_rollout * count, reset_num_timesteps=False)
        rates.append(per_rollout * count / (time.perf_counter() - started))
    spec = PolicySpec(architecture="bag", memory=False)  # what train --algo ppo trains now
    encoder = observation_encoder(spec, vocabulary, catalogue)
    settings = ppo.PPOSettings()
    torch.manual_seed(0)
    ours = ppo.Trainer(ppo.vector_env(episodes, settings, encoder, catalogue), build_policy(spec, encoder, catalogue), settings, seed=0)
    spent = {"env": 0.0, "rollout": 0.0, "update": 0.0}
    for name, owner, method in (("env", ours.env, "step"), ("rollout", ours, "_rollout"), ("update", ours, "_update")):
        def timed(*args: object, real: object = getattr(owner, method), name: str = name) -> object:
            started = time.perf_counter()
            try:
                return real(*args)  # type: ignore[operator]
            finally:
                spent[name] += time.perf_counter() - started
        setattr(owner, method, timed)
    ours.iterate()  # warm: the first rollout and update
    spent.update(env=0.0, rollout=0.0, update=0.0)
    started = time.perf_counter()
    for _ in range(rollouts):
        ours.iterate()
    seconds = time.perf_counter() - started
    rates.append(settings.per_rollout * rollouts / seconds)
    print(f"our PPO ({settings.envs} copies, {settings.rollout}-step rollouts, {settings.epochs} epochs of {settings.batch_size}), where the "
          f"time goes: env steps {spent['env'] / seconds:.0%}, the rollout's policy and bookkeeping {(spent['rollout'] - spent['env']) / seconds:.0%}, "
          f"updates {spent['update'] / seconds:.0%}")
    return rates[0], rates[1], rates[2]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, help="a split directory [default: --episodes train episodes generated here]")
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--envs", type=int, default=1024)
    parser.add_argument("--steps", type=int, default=300, help="batched steps (each steps every copy)")
    parser.add_argument("--single-steps", type=int, default=20_000)
    parser.add_argument("--ppo-envs", type=int, default=256, help="copies for MaskablePPO on the batched env (ours: PPOSettings')")
    parser.add_argument("--ppo-rollouts", type=int, default=8, help="timed rollouts of our PPO (each 256 x 64 env steps)")
    parser.add_argument("--sb3-rollouts", type=int, default=2, help="timed rollouts of each MaskablePPO")
    parser.add_argument("--skip-ppo", action="store_true")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        data = args.data
        if data is None:
            data = Path(tmp) / "train"
            generate_split(GenerateSettings(load_splits()["train"], args.episodes, seed=1, workers=1, shard_size=args.episodes), data)
        batch = LanguageRearrangementVectorEnv(data, args.envs, copy=False)  # as the trainers step it: the arrays are the env's own
        started = time.perf_counter()
        for index in range(len(batch.episodes)):
            batch._ready(index)
        compile_seconds = time.perf_counter() - started
        single = TokenObservation(LanguageRearrangementEnv(batch.episodes), batch.vocabulary)
        single_rate(single, 2_000)  # warm: every episode compiled into the single env's cache
        base = single_rate(single, args.single_steps)
        rate, looped = batched_rate(batch, args.steps)
        copied = batched_rate(LanguageRearrangementVectorEnv(data, args.envs), args.steps)[0]
        plain = uncompiled_rate(data, args.envs, max(2, args.steps // 100))
        print(f"episodes {len(batch.episodes)}, tables compiled in {compile_seconds:.2f}s ({compile_seconds / len(batch.episodes) * 1e3:.1f} ms each)")
        print(f"single TokenObservation env (baseline)      {base:>12,.0f} steps/s   1.0x")
        print(f"batched env, {args.envs} copies, numba        {rate:>12,.0f} steps/s   {rate / base:,.1f}x   "
              f"target {ENV_TARGET:,.0f} ({'met' if rate >= ENV_TARGET else 'not met'}), {ENV_RATIO:.0f}x ({'met' if rate / base >= ENV_RATIO else 'not met'})")
        print(f"  the same with copy=True (every call copies)  {copied:>12,.0f} steps/s   {copied / base:,.1f}x")
        print(f"  the loop, the masked random draw timed too  {looped:>12,.0f} steps/s   (the draw: {1 - looped / rate:.0%} of the loop)")
        print(f"batched env, {args.envs} copies, plain Python {plain:>12,.0f} steps/s   {plain / base:,.1f}x   (numba gives {rate / plain:,.0f}x)")
        if not args.skip_ppo:
            today, sb3, ours = ppo_rates(data, args.ppo_envs, args.ppo_rollouts, args.sb3_rollouts)
            print(f"PPO, today's trainer: DummyVecEnv of 8 (baseline) {today:>10,.0f} env steps/s   1.0x")
            print(f"PPO, MaskablePPO on the batched env, {args.ppo_envs} copies {sb3:>10,.0f} env steps/s   {sb3 / today:,.1f}x")
            print(f"PPO, ours on the batched env (train --algo ppo) {ours:>10,.0f} env steps/s   {ours / today:,.1f}x   "
                  f"target {PPO_TARGET:,.0f} ({'met' if ours >= PPO_TARGET else 'not met'}), {PPO_RATIO:.0f}x ({'met' if ours / today >= PPO_RATIO else 'not met'})")


if __name__ == "__main__":
    main()
