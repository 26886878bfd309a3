"""LLaRP-Scratch on CPU: PPO throughput with and without the key-value cache, and a wall-clock-bounded learning curve.

    python bench/llarp.py --data ROOT --fresh FRESH_ROOT --out OUT [--part speed|learn|image ...] [--llm scratch:2:64]
        [--envs 128] [--episodes 30000] [--iterations 3] [--minutes 15] [--eval-every 150] [--eval-episodes 200]
        [--image-encoder hf:PATH] [--image-size 128]

- speed: the same policy (same weights) trained by PPO over the same batched env, once acting through the
  LM's cache (one new position a step) and once recomputing the whole episode every step; env steps/s of
  whole PPO iterations (rollout and update) and of rollouts alone, by wall clock and by this process's CPU
  time (the machine is shared), with the ratio cached / uncached measured in the same run.
- learn: `langbench train --policy llarp`'s path (OUT/runs/llarp-scratch, from scratch) on ROOT's first --episodes
  train episodes for --minutes of training wall clock; every --eval-every seconds (not counted) the greedy
  policy plays the first --eval-episodes episodes of FRESH_ROOT/train, episodes it never trained on, once
  each; at the end `evaluate --agent learned`'s path plays --splits-episodes of every split and the fresh
  sample. OUT/llarp-learn.json keeps the curve and the table.
- image: the same PPO run (same policy seed, same env seed) with `--observation text` and with `--observation image`
  (--image-encoder, else a two-layer ViT built from a config into OUT/vit: random weights, nothing downloaded, so the
  figure is the camera's and the cache's cost, not a real encoder's), back to back: env steps/s of whole PPO iterations
  after a warm-up, the ratio image / text, and the share of frames the embedding cache answered.
OUT/llarp.md gets the tables.
"""

from __future__ import annotations

import argparse
import dataclasses
import csv
import json
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch

from langbench.env.dataset import EpisodeStore
from langbench.runs.loop import evaluate_dataset
from langbench.env.wrappers import Vocabulary, observer_lexicon
from langbench.episodes.reader import dataset_splits
from langbench.files import atomic_write
from langbench.learn.llarp import LlarpPolicy, LlarpSpec
from langbench.learn.llarp_image import CameraObservations, ImageEncoder
from langbench.learn.llarp_ppo import Trainer, make_optimizer, vector_env
from langbench.learn.llarp_run import LlarpSettings, build_llarp_policy, llarp_agent_factory, load_llarp, train_llarp
from langbench.world import load_catalogue


def _policy(llm: str, vocabulary: Vocabulary, catalogue: Any, seed: int) -> LlarpPolicy:
    torch.manual_seed(seed)
    return build_llarp_policy(LlarpSpec(llm), vocabulary, catalogue)[0]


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


def image(args: argparse.Namespace, episodes: Any, vocabulary: Vocabulary, catalogue: Any) -> dict[str, Any]:
    """PPO env steps/s with the camera through a frozen image encoder, against the same run on text observations."""
    name = args.image_encoder or f"hf:{_tiny_vit(args.out / 'vit', args.image_size)}"
    encoder = ImageEncoder(name)
    rows: dict[str, Any] = {"llm": args.llm, "envs": args.envs, "iterations": args.iterations, "image_encoder": name,
                            "image_size": args.image_size, "embedding": encoder.width}
    for observation in ("text", "image"):
        camera = observation == "image"
        torch.manual_seed(0)
        spec = LlarpSpec(args.llm, image_encoder=name if camera else None, image_size=args.image_size if camera else None)
        policy = build_llarp_policy(spec, vocabulary, catalogue, encoder.width if camera else 0)[0]
        env: Any = vector_env(episodes, args.envs, vocabulary, vocabulary, spec, catalogue)
        if camera:
            env = CameraObservations(env, encoder, args.image_size)
        trainer = Trainer(env, policy, make_optimizer(policy), 0)
        trainer.iterate()  # warm-up: numba, the episodes' tables, torch's first calls, the first frames
        if camera:
            env.lookups = env.drawn = 0
        whole = [_timed(trainer.iterate) for _ in range(args.iterations)]
        steps = args.envs * 32 * args.iterations
        rows[observation] = {"ppo_wall": steps / sum(w for w, _, _ in whole), "ppo_cpu": steps / sum(c for _, c, _ in whole)}
        if camera:
            rows["hit_rate"], rows["frames_drawn"] = env.hit_rate, env.drawn
        env.close()
    rows["ratio"] = {key: rows["image"][key] / rows["text"][key] for key in rows["text"]}
    return rows


def _tiny_vit(path: Path, size: int) -> Path:
    """A two-layer ViT on `size`-pixel frames with random weights, saved as a local pretrained model (nothing downloads)."""
    from transformers import ViTConfig, ViTImageProcessor, ViTModel

    if not (path / "config.json").exists():
        torch.manual_seed(0)
        ViTModel(ViTConfig(image_size=size, patch_size=16, hidden_size=64, num_hidden_layers=2, num_attention_heads=2,
                           intermediate_size=128)).save_pretrained(path)
        ViTImageProcessor(size={"height": size, "width": size}).save_pretrained(path)
    return path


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
    """`langbench train`'s own path (train_llarp, resumed at each evaluation point), then `evaluate --agent learned`'s."""
    out = args.out / "runs" / "llarp-scratch"
    settings = LlarpSettings(dataset_splits(args.data)["train"], out, args.llm, seed=0, steps=10**12, envs=args.envs)
    budget, trained, curve = args.minutes * 60, [0.0], []

    def until(metrics: Any) -> bool:
        trained[0] += metrics["seconds"]
        return trained[0] >= min(budget, (len(curve)) * args.eval_every)

    train_llarp(dataclasses.replace(settings, steps=0), episodes)  # the run at step 0
    while True:
        run = load_llarp(out, catalogue)
        rows = run_metrics(out)
        curve.append({"minutes": trained[0] / 60, "timesteps": int(run.meta["done"]),
                      "train_success": float(np.mean([float(r["success_rate"]) for r in rows[-8:]])) if rows else 0.0,
                      "unseen_success": evaluate(run.policy, fresh, args.eval_episodes, run.vocabulary, catalogue)})
        print(json.dumps(curve[-1]), flush=True)
        if trained[0] >= budget:
            break
        train_llarp(settings, episodes, until=until)
    result = {"llm": args.llm, "envs": args.envs, "episodes": len(episodes), "eval_episodes": args.eval_episodes, "curve": curve,
              "parameters": sum(p.numel() for p in run.policy.parameters())}
    if args.splits_episodes:
        factory = llarp_agent_factory(out)
        table = evaluate_dataset(args.data, factory, max_episodes=args.splits_episodes).to_json()
        unseen = evaluate_dataset(dataset_splits(args.fresh)["train"], factory, max_episodes=args.splits_episodes).to_json()
        result["splits"] = {name: split["success_rate"] for name, split in table["splits"].items()}
        result["splits"]["fresh"] = unseen["splits"]["train"]["success_rate"]
        result["splits"].update({name: agg["success_rate"] for name, agg in table["aggregate"].items() if agg})
        result["splits_episodes"] = args.splits_episodes
    return result


def run_metrics(run: Path) -> list[dict[str, str]]:
    with open(run / "metrics.csv", encoding="utf-8", newline="") as stream:
        return list(csv.DictReader(stream))


def report(out: Path) -> str:
    lines = ["# LLaRP-Scratch on CPU (bench/llarp.py)", ""]
    speed_file, learn_file, image_file = out / "llarp-speed.json", out / "llarp-learn.json", out / "llarp-image.json"
    if speed_file.exists():
        s = json.loads(speed_file.read_text())
        lines += [f"PPO env steps/s, {s['llm']}, {s['envs']} envs, {s['iterations']} iterations each (machine shared: wall and CPU time):", "",
                  "| | PPO (wall) | PPO (CPU) | rollout (wall) | rollout (CPU) |", "|---|---|---|---|---|"]
        for name in ("cache", "no_cache", "ratio"):
            fmt = "{:.1f}x" if name == "ratio" else "{:,.0f}"
            lines.append(f"| {name} | " + " | ".join(fmt.format(s[name][k]) for k in ("ppo_wall", "ppo_cpu", "rollout_wall", "rollout_cpu")) + " |")
        lines.append("")
    if image_file.exists():
        i = json.loads(image_file.read_text())
        lines += [f"PPO env steps/s, {i['llm']}, {i['envs']} envs, {i['iterations']} iterations each, --observation image through "
                  f"{i['image_encoder']} ({i['embedding']}-wide embedding) at {i['image_size']} px against text:", "",
                  "| | PPO (wall) | PPO (CPU) |", "|---|---|---|"]
        for name in ("text", "image", "ratio"):
            fmt = "{:.2f}x" if name == "ratio" else "{:,.0f}"
            lines.append(f"| {name} | " + " | ".join(fmt.format(i[name][k]) for k in ("ppo_wall", "ppo_cpu")) + " |")
        lines += ["", f"Frame embeddings answered by the cache: {100 * i['hit_rate']:.1f}% ({i['frames_drawn']:,} frames drawn).", ""]
    if learn_file.exists():
        c = json.loads(learn_file.read_text())
        lines += [f"Learning, {c['llm']} ({c['parameters']:,} parameters), {c['envs']} envs, {c['episodes']:,} train episodes; "
                  f"unseen: the first {c['eval_episodes']} fresh train episodes, greedy:", "",
                  "| minutes | env steps | train success (rollouts) | unseen success |", "|---|---|---|---|"]
        lines += [f"| {p['minutes']:.1f} | {p['timesteps']:,} | {100 * p['train_success']:.0f}% | {100 * p['unseen_success']:.0f}% |" for p in c["curve"]]
        if "splits" in c:
            names = sorted(c["splits"])
            lines += ["", f"`evaluate --agent learned` on the run at the end, {c['splits_episodes']} episodes a split (fresh: unseen train):", "",
                      "| " + " | ".join(names) + " |", "|" + "---|" * len(names),
                      "| " + " | ".join(f"{100 * c['splits'][n]:.0f}" for n in names) + " |"]
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, required=True)
    parser.add_argument("--fresh", type=Path, required=True)
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--part", action="append", choices=["speed", "learn", "image"])
    parser.add_argument("--llm", default="scratch:2:64")
    parser.add_argument("--envs", type=int, default=128)
    parser.add_argument("--episodes", type=int, default=30_000)
    parser.add_argument("--iterations", type=int, default=3)
    parser.add_argument("--minutes", type=float, default=15.0)
    parser.add_argument("--eval-every", type=float, default=150.0)
    parser.add_argument("--eval-episodes", type=int, default=200)
    parser.add_argument("--image-encoder", default=None, help="image: hf:PATH [default: a two-layer ViT built into OUT/vit]")
    parser.add_argument("--image-size", type=int, default=128, help="image: the camera frames' side in pixels")
    parser.add_argument("--splits-episodes", type=int, default=100, help="learn: evaluate the final run on every split (0: skip)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    args.out.mkdir(parents=True, exist_ok=True)
    catalogue = load_catalogue()
    episodes = EpisodeStore([dataset_splits(args.data)["train"]], limit=args.episodes)
    fresh = EpisodeStore([dataset_splits(args.fresh)["train"]], limit=args.eval_episodes)
    vocabulary = Vocabulary.build((e.instruction for e in episodes), observer_lexicon(catalogue))
    for part in args.part or ["speed", "learn"]:
        if part == "learn":
            result = learn(args, episodes, vocabulary, catalogue, fresh)
        else:
            result = (speed if part == "speed" else image)(args, episodes, vocabulary, catalogue)
        atomic_write(args.out / f"llarp-{part}.json", (json.dumps(result, indent=2) + "\n").encode())
        atomic_write(args.out / "llarp.md", report(args.out).encode())
    print(report(args.out))


if __name__ == "__main__":
    main()
