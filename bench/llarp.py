"""LLaRP-Scratch on CPU: PPO throughput with and without the key-value cache, and a wall-clock-bounded learning curve.

    python bench/llarp.py --data ROOT --fresh FRESH_ROOT --out OUT [--part speed|learn ...] [--llm scratch:2:64]
        [--envs 128] [--episodes 30000] [--iterations 3] [--minutes 15] [--eval-every 150] [--eval-episodes 200]

- speed: the same policy (same weights) trained by PPO over the same batched env, once acting through the
  LM's cache (one new position a step) and once recomputing the whole episode every step; env steps/s of
  whole PPO iterations (rollout and update) and of rollouts alone, by wall clock and by this process's CPU
  time (the machine is shared), with the ratio cached / uncached measured in the same run.
- learn: PPO from scratch on ROOT's first --episodes train episodes for --minutes of training wall clock;
  every --eval-every seconds (not counted) the greedy policy plays the first --eval-episodes episodes of
  FRESH_ROOT/train, episodes it never trained on, once each. OUT/llarp-learn.json keeps the curve.
OUT/llarp.md gets the tables.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch

from langbench.env.dataset import EpisodeStore
from langbench.env.wrappers import Vocabulary, observer_lexicon
from langbench.episodes.reader import dataset_splits
from langbench.files import atomic_write
from langbench.learn.llarp import LlarpPolicy, LlarpSpec, load_llm
from langbench.learn.llarp_ppo import Trainer, make_optimizer, vector_env
from langbench.world import load_catalogue


def _policy(llm: str, vocabulary: Vocabulary, catalogue: Any, seed: int) -> LlarpPolicy:
    from langbench.env.wrappers import ObservationEncoder

    spec = LlarpSpec(llm)
    torch.manual_seed(seed)
    lm, _ = load_llm(llm, vocabulary.size, spec.instruction_length)
    encoder = ObservationEncoder(catalogue, vocabulary, None, spec.instruction_length, spec.feedback_length)
    return LlarpPolicy(spec, lm, encoder.space, len(encoder.actions)).train(False)


def _timed(call: Any) -> tuple[float, float, Any]:
    wall, cpu = time.perf_counter(), time.process_time()
    result = call()
    return time.perf_counter() - wall, time.process_time() - cpu, result


def speed(args: argparse.Namespace, episodes: Any, vocabulary: Vocabulary, catalogue: Any) -> dict[str, Any]:
    policy = _policy(args.llm, vocabulary, catalogue, 0)
    state = {k: v.clone() for k, v in policy.state_dict().items()}
    rows: dict[str, Any] = {"llm": args.llm, "envs": args.envs, "iterations": args.iterations}
    for cache in (False, True):
        policy.load_state_dict(state)
        env = vector_env(episodes, args.envs, vocabulary, vocabulary, policy.spec, catalogue)
        trainer = Trainer(env, policy, make_optimizer(policy), 0, cache=cache)
        trainer.iterate()  # warm-up: numba, the episodes' tables, torch's first calls
        whole = [_timed(trainer.iterate) for _ in range(args.iterations)]
        acting = [_timed(trainer.rollout_only) for _ in range(args.iterations)]
        steps = trainer.env.num_envs * 32 * args.iterations
        name = "cache" if cache else "no_cache"
        rows[name] = {"ppo_wall": steps / sum(w for w, _, _ in whole), "ppo_cpu": steps / sum(c for _, c, _ in whole),
                      "rollout_wall": steps / sum(w for w, _, _ in acting), "rollout_cpu": steps / sum(c for _, c, _ in acting)}
        env.close()
    rows["ratio"] = {key: rows["cache"][key] / rows["no_cache"][key] for key in rows["cache"]}
    return rows


def evaluate(policy: LlarpPolicy, fresh: Any, count: int, vocabulary: Vocabulary, catalogue: Any, batch: int = 100) -> float:
    """Success of the greedy policy on the first `count` episodes of `fresh`, each played once from its start."""
    successes = []
    for start in range(0, count, batch):
        indices = np.arange(start, min(start + batch, count))
        env = vector_env(fresh, len(indices), vocabulary, vocabulary, policy.spec, catalogue)
        observations, _ = env.reset(seed=0, options={"episode_index": indices})
        state, starts = policy.initial_state(len(indices)), torch.ones(len(indices), dtype=torch.bool)
        outcome = np.full(len(indices), -1)
        while (outcome < 0).any():
            logits, _, state = policy.step({k: torch.as_tensor(v) for k, v in observations.items()}, state, starts,
                                           torch.as_tensor(env.action_masks()))
            observations, _, terminated, truncated, infos = env.step(logits.argmax(1).numpy())
            ended = (terminated | truncated) & (outcome < 0)
            outcome[ended] = infos["success"][ended]
            starts = torch.as_tensor(terminated | truncated)
        env.close()
        successes.extend(outcome.tolist())
    return float(np.mean(successes))


def learn(args: argparse.Namespace, episodes: Any, vocabulary: Vocabulary, catalogue: Any, fresh: Any) -> dict[str, Any]:
    policy = _policy(args.llm, vocabulary, catalogue, 0)
    env = vector_env(episodes, args.envs, vocabulary, vocabulary, policy.spec, catalogue)
    trainer = Trainer(env, policy, make_optimizer(policy), 0)
    curve = [{"minutes": 0.0, "timesteps": 0, "unseen_success": evaluate(policy, fresh, args.eval_episodes, vocabulary, catalogue),
              "train_success": 0.0}]
    trained, next_eval, recent = 0.0, args.eval_every, []
    while trained < args.minutes * 60:
        wall, _, metrics = _timed(trainer.iterate)
        trained += wall
        recent.append(metrics["success_rate"])
        if trained >= next_eval or trained >= args.minutes * 60:
            curve.append({"minutes": trained / 60, "timesteps": trainer.timesteps, "train_success": float(np.mean(recent[-8:])),
                          "unseen_success": evaluate(policy, fresh, args.eval_episodes, vocabulary, catalogue)})
            print(json.dumps(curve[-1]), flush=True)
            next_eval += args.eval_every
    env.close()
    return {"llm": args.llm, "envs": args.envs, "episodes": len(episodes), "eval_episodes": args.eval_episodes, "curve": curve,
            "parameters": sum(p.numel() for p in policy.parameters())}


def report(out: Path) -> str:
    lines = ["# LLaRP-Scratch on CPU (bench/llarp.py)", ""]
    speed_file, learn_file = out / "llarp-speed.json", out / "llarp-learn.json"
    if speed_file.exists():
        s = json.loads(speed_file.read_text())
        lines += [f"PPO env steps/s, {s['llm']}, {s['envs']} envs, {s['iterations']} iterations each (machine shared: wall and CPU time):", "",
                  "| | PPO (wall) | PPO (CPU) | rollout (wall) | rollout (CPU) |", "|---|---|---|---|---|"]
        for name in ("cache", "no_cache", "ratio"):
            fmt = "{:.1f}x" if name == "ratio" else "{:,.0f}"
            lines.append(f"| {name} | " + " | ".join(fmt.format(s[name][k]) for k in ("ppo_wall", "ppo_cpu", "rollout_wall", "rollout_cpu")) + " |")
        lines.append("")
    if learn_file.exists():
        c = json.loads(learn_file.read_text())
        lines += [f"Learning, {c['llm']} ({c['parameters']:,} parameters), {c['envs']} envs, {c['episodes']:,} train episodes; "
                  f"unseen: the first {c['eval_episodes']} fresh train episodes, greedy:", "",
                  "| minutes | env steps | train success (rollouts) | unseen success |", "|---|---|---|---|"]
        lines += [f"| {p['minutes']:.1f} | {p['timesteps']:,} | {100 * p['train_success']:.0f}% | {100 * p['unseen_success']:.0f}% |" for p in c["curve"]]
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, required=True)
    parser.add_argument("--fresh", type=Path, required=True)
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--part", action="append", choices=["speed", "learn"])
    parser.add_argument("--llm", default="scratch:2:64")
    parser.add_argument("--envs", type=int, default=128)
    parser.add_argument("--episodes", type=int, default=30_000)
    parser.add_argument("--iterations", type=int, default=3)
    parser.add_argument("--minutes", type=float, default=15.0)
    parser.add_argument("--eval-every", type=float, default=150.0)
    parser.add_argument("--eval-episodes", type=int, default=200)
    args = parser.parse_args()
    torch.set_num_threads(1)
    args.out.mkdir(parents=True, exist_ok=True)
    catalogue = load_catalogue()
    episodes = EpisodeStore([dataset_splits(args.data)["train"]], limit=args.episodes)
    fresh = EpisodeStore([dataset_splits(args.fresh)["train"]], limit=args.eval_episodes)
    vocabulary = Vocabulary.build((e.instruction for e in episodes), observer_lexicon(catalogue))
    for part in args.part or ["speed", "learn"]:
        result = speed(args, episodes, vocabulary, catalogue) if part == "speed" else learn(args, episodes, vocabulary, catalogue, fresh)
        atomic_write(args.out / f"llarp-{part}.json", (json.dumps(result, indent=2) + "\n").encode())
        atomic_write(args.out / "llarp.md", report(args.out).encode())
    print(report(args.out))


if __name__ == "__main__":
    main()
