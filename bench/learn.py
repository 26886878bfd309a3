"""Learned baselines: the generalization table, the data-efficiency curve and the training costs, resumable.

    python bench/learn.py --data ROOT --fresh FRESH_ROOT --out OUT [--part curve|table|costs ...]
        [--seeds 3] [--points 500,2000,10000,50000,150000] [--bc-epochs 8] [--bc-min-samples 300000] [--ppo-steps 200000]
        [--eval-episodes 100]

ROOT holds the default splits (`langbench generate --split all --seed 0`); FRESH_ROOT/train is a fresh
sample of the train distribution (`langbench generate --split train --num-episodes 100 --seed 1`),
episodes no run trained on. Every run trains into OUT/runs/NAME (resumable, `langbench train`) in its
own process, and its evaluation is kept in OUT/results/NAME.json as soon as it finishes, so the bench
may be stopped and rerun. Each rerun rewrites OUT/learn.md (the tables, with cells not yet measured
marked) and OUT/curve.png from every result kept so far.

- table: BC on the first 150,000 train episodes (all of the default split), --seeds seeds, every split at
  --eval-episodes episodes plus the fresh sample; success and the standard error over seeds, beside the
  paper's LSTM-Flan and LLaRP-Scratch rows (its appendix, Table 5).
- curve: BC and PPO (sb3-contrib MaskablePPO, invalid skills masked, --ppo-steps env steps) at each point of
  --points train episodes, one seed a point (Figure 4c of the paper). BC trains --bc-epochs epochs, or as
  many as it takes to see --bc-min-samples samples on a small point (500 episodes are about 2,000 steps:
  8 epochs would be 16,000 gradient samples, far from fitted).
- costs: the random agent's env.step throughput (the baseline, measured here) against BC samples/s and PPO
  env steps/s, with each run's wall time and peak memory.
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing
import resource
import time
from pathlib import Path
from typing import Any

import numpy as np

from langbench.env.evaluate import evaluate_dataset, standard_error
from langbench.files import atomic_write, written_aside

PAPER = {  # success %, the paper's appendix Table 5
    "LSTM-Flan": {"total": 25, "behavior_generalization": 28, "paraphrastic_robustness": 23, "train": 98, "new_scenes": 95,
                  "rephrasing": 85, "novel_objects": 83, "multiple_rearrangements": 19, "referring_expressions": 6, "context": 15,
                  "irrelevant_text": 5, "multiple_objects": 0, "spatial_relationships": 4, "conditional_instructions": 10},
    "LLaRP-Scratch": {"total": 17, "behavior_generalization": 18, "paraphrastic_robustness": 16, "train": 90, "new_scenes": 90,
                      "rephrasing": 59, "novel_objects": 58, "multiple_rearrangements": 15, "referring_expressions": 3, "context": 4,
                      "irrelevant_text": 13, "multiple_objects": 0, "spatial_relationships": 3, "conditional_instructions": 1},
}
COLUMNS = ("total", "behavior_generalization", "paraphrastic_robustness", "train", "fresh", "new_scenes", "rephrasing", "novel_objects",
           "multiple_rearrangements", "referring_expressions", "context", "irrelevant_text", "multiple_objects",
           "spatial_relationships", "conditional_instructions")
TITLES = {"total": "Total", "behavior_generalization": "Behavior", "paraphrastic_robustness": "Paraphrastic", "train": "Train",
          "fresh": "Train (unseen)", "new_scenes": "Scene", "rephrasing": "Rephrasing", "novel_objects": "Novel obj.",
          "multiple_rearrangements": "Multi. rearr.", "referring_expressions": "Referring", "context": "Context",
          "irrelevant_text": "Irrelevant", "multiple_objects": "Multi. obj.", "spatial_relationships": "Spatial",
          "conditional_instructions": "Conditional"}
FULL = 150_000


def _write(path: Path, text: str) -> None:
    atomic_write(path, text.encode("utf-8"))


def _train_child(settings: dict[str, Any], queue: Any) -> None:
    """In a fresh process: train (resuming), then report the wall time and this process's peak RSS."""
    from langbench.learn.train import Algo, TrainSettings, train

    started = time.perf_counter()
    result = train(TrainSettings(Algo(settings["algo"]), Path(settings["data"]), Path(settings["out"]), seed=settings["seed"],
                                 episodes=settings["episodes"], epochs=settings.get("epochs"), steps=settings.get("steps"),
                                 workers=2))
    queue.put({"seconds": time.perf_counter() - started, "peak_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
               "metrics": result.metrics})


def train_run(settings: dict[str, Any]) -> dict[str, Any]:
    context = multiprocessing.get_context("spawn")
    queue = context.Queue()
    process = context.Process(target=_train_child, args=(settings, queue))
    process.start()
    report = queue.get()
    process.join()
    if process.exitcode:
        raise SystemExit(f"training {settings['out']} failed (exit {process.exitcode})")
    return report


def evaluate_run(run: Path, data: Path, fresh: Path, episodes: int) -> dict[str, Any]:
    from langbench.learn.agent import learned_agent_factory

    started = time.perf_counter()
    factory = learned_agent_factory(run)
    result = evaluate_dataset(data, factory, max_episodes=episodes).to_json()
    unseen = evaluate_dataset(fresh / "train", factory, max_episodes=episodes).to_json()
    success = {name: split["success_rate"] for name, split in result["splits"].items()}
    success["fresh"] = unseen["splits"]["train"]["success_rate"]
    success.update({name: aggregate["success_rate"] for name, aggregate in result["aggregate"].items() if aggregate})
    return {"success": success, "episodes": episodes, "evaluation_seconds": time.perf_counter() - started}


def run_once(out: Path, name: str, settings: dict[str, Any], data: Path, fresh: Path, episodes: int) -> dict[str, Any]:
    """The run's kept result, or train it (resuming), evaluate it and keep the result."""
    target = out / "results" / f"{name}.json"
    if target.exists():
        return json.loads(target.read_text(encoding="utf-8"))
    print(f"== {name}: training", flush=True)
    report = train_run({**settings, "data": str(data), "out": str(out / "runs" / name)})
    print(f"== {name}: trained in {report['seconds']:.0f} s, evaluating", flush=True)
    result = {"name": name, "settings": settings, **report, **evaluate_run(out / "runs" / name, data, fresh, episodes)}
    _write(target, json.dumps(result, indent=1))
    print(f"== {name}: total {100 * result['success'].get('total', float('nan')):.1f}%", flush=True)
    return result


def random_step_rate(data: Path, steps: int = 20_000) -> float:
    """The baseline: env.step calls per second of the random agent on the train split, one core."""
    from langbench.env import LanguageRearrangementEnv

    env = LanguageRearrangementEnv(data / "train")
    actions = np.random.default_rng(0).integers(0, len(env.action_names), steps)
    env.reset(seed=0)
    started = time.perf_counter()
    for action in actions:
        if any(env.step(int(action))[2:4]):
            env.reset()
    return steps / (time.perf_counter() - started)


def replay_rate(data: Path, episodes: int = 2_000) -> tuple[float, float]:
    """Episodes per second (one process) that the stored plans replay into a fresh step cache, and steps per episode."""
    import tempfile

    from langbench.episodes import read_manifest
    from langbench.learn.replay import replayed_steps
    from langbench.learn.train import train_split

    split = train_split(data)
    count = 0
    for shard in read_manifest(split).shards:  # whole shards: the cache replays shard by shard
        if count >= episodes:
            break
        count += shard.episodes
    with tempfile.TemporaryDirectory() as cache:
        started = time.perf_counter()
        steps = replayed_steps(split, count, Path(cache))
        return count / (time.perf_counter() - started), len(steps) / count


def _cell(values: list[float]) -> str:
    if not values:
        return "not yet measured"
    mean = 100 * float(np.mean(values))
    return f"{mean:.0f} ± {100 * standard_error(values):.0f}" if len(values) > 1 else f"{mean:.0f}"


def report(out: Path, results: dict[str, dict[str, Any]], seeds: int, points: list[int], baseline: dict[str, float] | None) -> str:
    lines = ["# Learned baselines", "", f"Success % on {next(iter(results.values()))['episodes'] if results else '?'} episodes per split; "
             "BC (ours): mean ± standard error over seeds. Train: episodes trained on; Train (unseen): a fresh sample.", "",
             "| | " + " | ".join(TITLES[c] for c in COLUMNS) + " |", "|---|" + "---|" * len(COLUMNS)]
    table = [results[f"bc-{FULL}-s{seed}"] for seed in range(seeds) if f"bc-{FULL}-s{seed}" in results]
    lines.append(f"| BC, 150,000 episodes ({len(table)}/{seeds} seeds) | " + " | ".join(_cell([r["success"][c] for r in table if c in r["success"]]) for c in COLUMNS) + " |")
    for name, row in PAPER.items():
        lines.append(f"| {name} (paper) | " + " | ".join(str(row.get(c, "-")) for c in COLUMNS) + " |")
    lines += ["", "## Data efficiency (one seed a point)", "", "PPO is sb3-contrib's MaskablePPO: invalid skills are masked (TokenObservation.action_masks).", "", "| train episodes | BC epochs | BC Total | BC Train (unseen) | PPO Total | PPO Train (unseen) |", "|---|---|---|---|---|---|"]
    for point in points:
        bc = results.get(f"bc-{point}-s0")
        cells = [str(bc["settings"]["epochs"]) if bc else "-"]
        for algo in ("bc", "ppo"):
            result = results.get(f"{algo}-{point}-s0")
            cells += [_cell([result["success"][c]]) if result and c in result["success"] else "not yet measured" for c in ("total", "fresh")]
        lines.append(f"| {point:,} | " + " | ".join(cells) + " |")
    lines += ["", "## Costs (2 cores, shared)", ""]
    if baseline:
        lines.append(f"Baseline: the random agent's env.step, {baseline['random_env_steps_per_second']:,.0f} steps/s on one core. "
                     f"Replaying the stored plans into the step cache: {baseline['replay_episodes_per_second']:,.0f} episodes/s "
                     f"on one core ({baseline['steps_per_episode']:.2f} steps an episode).")
        bc_rates = [float(r["samples_per_second"]) for n, res in results.items() if n.startswith("bc") for r in res["metrics"]]
        if bc_rates:
            steps = FULL * baseline["steps_per_episode"]
            replay = FULL / (2 * baseline["replay_episodes_per_second"])
            epoch = steps / float(np.mean(bc_rates))
            lines.append(f"Projected BC on 150,000 episodes at these rates: replay {replay / 60:.1f} min with 2 workers (once per dataset), "
                         f"then {epoch / 60:.1f} min an epoch ({steps:,.0f} samples).")
    lines += ["", "| run | wall time | peak memory | throughput | vs random env.step |", "|---|---|---|---|---|"]
    for name, result in sorted(results.items()):
        rows = result["metrics"]
        if name.startswith("bc"):
            rate, unit = float(np.mean([float(r["samples_per_second"]) for r in rows])), "BC samples/s"
        else:
            rate, unit = float(np.mean([float(r["steps_per_second"]) for r in rows])), "PPO env steps/s"
        ratio = f"{rate / baseline['random_env_steps_per_second']:.3f}x" if baseline else "-"
        lines.append(f"| {name} | {result['seconds'] / 60:.1f} min train + {result['evaluation_seconds'] / 60:.1f} min eval | "
                     f"{result['peak_mib']:.0f} MiB | {rate:,.0f} {unit} | {ratio} |")
    text = "\n".join(lines) + "\n"
    _write(out / "learn.md", text)
    _plot(out, results, points)
    return text


def _plot(out: Path, results: dict[str, dict[str, Any]], points: list[int]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(1, 2, figsize=(9, 3.5))
    for axis, column in zip(axes, ("total", "fresh")):
        for algo, label in (("bc", "BC"), ("ppo", "PPO (masked)")):
            measured = [(p, results[f"{algo}-{p}-s0"]["success"][column]) for p in points
                        if column in results.get(f"{algo}-{p}-s0", {}).get("success", {})]
            if measured:
                axis.plot([p for p, _ in measured], [100 * s for _, s in measured], marker="o", label=label)
        axis.set_xscale("log")
        axis.set_xlabel("train episodes")
        axis.set_ylabel("success %")
        axis.set_title(TITLES[column])
        axis.legend()
    figure.tight_layout()
    with written_aside(out / "curve.png") as temporary:
        figure.savefig(temporary, dpi=120)
    plt.close(figure)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, required=True)
    parser.add_argument("--fresh", type=Path, required=True)
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--part", action="append", choices=["curve", "table", "costs"], help="[default: all, curve first]")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--points", default="500,2000,10000,50000,150000")
    parser.add_argument("--bc-epochs", type=int, default=8)
    parser.add_argument("--bc-min-samples", type=int, default=300_000)
    parser.add_argument("--ppo-steps", type=int, default=200_000)
    parser.add_argument("--eval-episodes", type=int, default=100)
    parser.add_argument("--report-only", action="store_true", help="Rewrite learn.md and curve.png from the kept results only.")
    args = parser.parse_args()
    parts = args.part or ["costs", "curve", "table"]
    points = [int(p) for p in args.points.split(",")]
    (args.out / "results").mkdir(parents=True, exist_ok=True)
    baseline_file = args.out / "results" / "baseline.json"
    if "costs" in parts and not args.report_only:
        rate, per_episode = replay_rate(args.data)
        _write(baseline_file, json.dumps({"random_env_steps_per_second": random_step_rate(args.data), "replay_episodes_per_second": rate,
                                          "steps_per_episode": per_episode}))
    baseline = json.loads(baseline_file.read_text()) if baseline_file.exists() else None
    if not args.report_only:
        for point in points if "curve" in parts else ():
            epochs = max(args.bc_epochs, math.ceil(args.bc_min_samples / (point * baseline["steps_per_episode"]))) if baseline else args.bc_epochs
            for algo, budget in (("bc", {"epochs": epochs}), ("ppo", {"steps": args.ppo_steps})):
                run_once(args.out, f"{algo}-{point}-s0", {"algo": algo, "seed": 0, "episodes": point, **budget}, args.data, args.fresh,
                         args.eval_episodes)
        for seed in range(args.seeds) if "table" in parts else ():
            run_once(args.out, f"bc-{FULL}-s{seed}", {"algo": "bc", "seed": seed, "episodes": FULL, "epochs": args.bc_epochs},
                     args.data, args.fresh, args.eval_episodes)
    results = {path.stem: json.loads(path.read_text()) for path in sorted((args.out / "results").glob("*-s*.json"))}
    print(report(args.out, results, args.seeds, points, baseline))


if __name__ == "__main__":
    main()
