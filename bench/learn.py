"""Learned baselines: the generalization table, the data-efficiency curve and the training costs, resumable.

    python bench/learn.py --data ROOT --fresh FRESH_ROOT --out OUT [--part costs|ablation|curve|table|finetune|scale ...]
        [--seeds 3] [--points 500,2000,10000,50000,150000] [--ablation-points 3000,30000] [--ppo-steps 10000000]
        [--scale-steps 10000000,50000000]
        [--eval-episodes 100] [--ablation-splits new_scenes,rephrasing] [--ablation-variants full,no-mentions,...]

ROOT holds the default splits (`langbench generate --split all --seed 0`); FRESH_ROOT/train is a fresh
sample of the train distribution (`langbench generate --split train --num-episodes 100 --seed 1`),
episodes no run trained on. Every run trains into OUT/runs/NAME (resumable, `langbench train`) in its
own process, and its evaluation is kept in OUT/results/NAME.json as soon as it finishes, so the bench
may be stopped and rerun. Each rerun rewrites OUT/learn.md (the tables, with cells not yet measured
marked) and OUT/curve.png from every result kept so far.

- table: BC on the first 150,000 train episodes (all of the default split), --seeds seeds, every split at
  --eval-episodes episodes plus the fresh sample; success and the standard error over seeds, beside the
  paper's LSTM-Flan and LLaRP-Scratch rows (its appendix, Table 5).
- ablation: BC at each of --ablation-points train episodes, one seed, as the full episode policy (GRU state,
  memory, pointer features, detours), without the pointer, without the memory, without the recurrence and
  without both, with the scratch text encoder instead of the bag, and without the detoured replays, on the
  fresh sample and --ablation-splits (every split when empty): what each part adds.
- curve: BC and PPO (train --algo ppo: learn/ppo.py, invalid skills masked, --ppo-steps env steps) at each point of
  --points train episodes, one seed a point (Figure 4c of the paper).
- finetune: PPO of the episode policy (learn/ppo_episode.py) from the seed-0 table run's weights, --finetune-steps env steps
  on the 150,000 train episodes, every split evaluated: what RL on the reward adds to (or takes from) the clone.
- scale: PPO from scratch (the bag policy, `train --algo ppo`'s defaults) on the 150,000 train episodes at each of
  --scale-steps env steps, one run continued from each budget to the next (a resumed PPO run is the run left alone),
  every split evaluated at each budget. PPO from BC's weights at any budget is --part finetune --finetune-steps N.
- costs: the random agent's env.step throughput (the baseline, measured here) against BC samples/s and PPO
  env steps/s, with each run's wall time and peak memory; and a learned agent's step (observation to skill)
  for each architecture against the feed-forward sb3 policy's (the one before the episode policy).

Every BC run trains with `langbench train`'s defaults (learn.schedule: until the held-out loss stops
improving, or its sample budget), so the bench measures what the CLI gives.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import resource
import time
from pathlib import Path
from typing import Any

import numpy as np

from langbench.runs.loop import evaluate_dataset
from langbench.runs.scores import standard_error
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
                                 workers=2, policy=settings.get("policy"), memory=settings.get("memory", True),
                                 text_encoder=settings.get("text_encoder"), detours=settings.get("detours", True),
                                 mentions=settings.get("mentions"), init=Path(settings["init"]) if settings.get("init") else None))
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


def evaluate_run(run: Path, data: Path, fresh: Path, episodes: int, splits: tuple[str, ...] = ()) -> dict[str, Any]:
    from langbench.learn.agent import learned_agent_factory

    started = time.perf_counter()
    factory = learned_agent_factory(run)
    result = evaluate_dataset(data, factory, splits=splits, max_episodes=episodes).to_json()
    unseen = evaluate_dataset(fresh / "train", factory, max_episodes=episodes).to_json()
    success = {name: split["success_rate"] for name, split in result["splits"].items()}
    success["fresh"] = unseen["splits"]["train"]["success_rate"]
    success.update({name: aggregate["success_rate"] for name, aggregate in result["aggregate"].items() if aggregate})
    return {"success": success, "episodes": episodes, "evaluation_seconds": time.perf_counter() - started}


def run_once(out: Path, name: str, settings: dict[str, Any], data: Path, fresh: Path, episodes: int,
             splits: tuple[str, ...] = (), run: str | None = None) -> dict[str, Any]:
    """The run's kept result, or train it (resuming), evaluate it and keep the result; `run` names a run directory
    other than `name`, which a larger budget continues."""
    target = out / "results" / f"{name}.json"
    if target.exists():
        return json.loads(target.read_text(encoding="utf-8"))
    print(f"== {name}: training", flush=True)
    report = train_run({**settings, "data": str(data), "out": str(out / "runs" / (run or name))})
    print(f"== {name}: trained in {report['seconds']:.0f} s, evaluating", flush=True)
    result = {"name": name, "settings": settings, **report, **evaluate_run(out / "runs" / (run or name), data, fresh, episodes, splits)}
    _write(target, json.dumps(result, indent=1))
    print(f"== {name}: unseen train {100 * result['success']['fresh']:.1f}%", flush=True)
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
    """Episodes per second (one process) that the stored plans replay into a fresh step cache, each plan and its detoured
    copy as BC trains on them (learn.replay), and the steps BC trains on per episode."""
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
        steps = replayed_steps(split, count, Path(cache), detours=True)
        return count / (time.perf_counter() - started), len(steps) / count


ABLATION = {"full": {"policy": "recurrent", "memory": True}, "no-mentions": {"mentions": False},
            "no-memory": {"policy": "recurrent", "memory": False}, "no-recurrence": {"policy": "feedforward", "memory": True},
            "neither": {"policy": "feedforward", "memory": False}, "scratch-encoder": {"text_encoder": "scratch"},
            "no-detours": {"detours": False}}
ABLATION_TITLES = {"full": "the default: GRU state, memory, pointer, detours", "no-mentions": "full, without the pointer (--no-mentions)",
                   "no-memory": "full, without the memory", "no-recurrence": "full, without the GRU (feed-forward)",
                   "neither": "full, without the GRU and the memory", "scratch-encoder": "the scratch GRU text encoder (so no pointer)",
                   "no-detours": "full, trained on the plans alone (no detours)"}


def agent_step_seconds(fresh: Path, rounds: int = 5, steps: int = 300) -> dict[str, float]:
    """Seconds per learned-agent step (encode the observation, choose a skill) of each architecture, one core.

    Untrained weights, rounds interleaved so that a shared machine's load falls on every architecture
    alike; the feed-forward sb3 policy is the one before the episode policy. The env is stepped with a
    random valid skill other than STOP, not the untrained policy's own choice: an untrained episode policy
    says STOP at once, and its "steps" would all be episode starts (the instruction encoded each time),
    where a trained one's episodes run their course.
    """
    import torch

    from langbench.env import LanguageRearrangementEnv
    from langbench.env.wrappers import Vocabulary, observer_lexicon
    from langbench.learn.agent import Actor, build_policy, observation_encoder
    from langbench.learn.policy import PolicySpec
    from langbench.world import load_catalogue

    torch.set_num_threads(1)
    catalogue = load_catalogue()
    env = LanguageRearrangementEnv(fresh / "train", catalogue=catalogue)
    vocabulary = Vocabulary.build((episode.instruction for episode in env.episodes), observer_lexicon(catalogue))
    specs = {"sb3": PolicySpec(architecture="sb3", memory=False), "recurrent": PolicySpec(text_encoder="bag", mentions=True),
             "feedforward": PolicySpec(architecture="feedforward", text_encoder="bag", mentions=True),  # the episode policies as bc trains them
             "recurrent-scratch": PolicySpec(text_encoder="scratch")}
    spent = dict.fromkeys(specs, 0.0)
    for _ in range(rounds):
        for name, spec in specs.items():
            torch.manual_seed(0)
            encoder = observation_encoder(spec, vocabulary, catalogue)
            actor = Actor(build_policy(spec, encoder, catalogue))
            actor.policy.train(False)
            rng = np.random.default_rng(0)
            observation, _ = env.reset(seed=0)
            for _ in range(steps):
                started = time.perf_counter()
                mask = encoder.action_mask(observation)
                actor.choose(encoder.encode(observation), mask, True, rng)
                spent[name] += time.perf_counter() - started
                action = int(rng.choice(np.flatnonzero(mask[:-1])))  # STOP is the last skill
                encoder.record(action)
                observation, _, terminated, truncated, _ = env.step(action)
                if terminated or truncated:
                    observation, _ = env.reset()
                    encoder.reset()
                    actor.reset()
    return {name: seconds / (rounds * steps) for name, seconds in spent.items()}


def _cell(values: list[float]) -> str:
    if not values:
        return "not yet measured"
    mean = 100 * float(np.mean(values))
    return f"{mean:.0f} ± {100 * standard_error(values):.0f}" if len(values) > 1 else f"{mean:.0f}"


def _minutes(results: list[dict[str, Any]]) -> str:
    train = sum(r["seconds"] for r in results) / 60
    return f"{train:.0f} min training + {sum(r['evaluation_seconds'] for r in results) / 60:.0f} min evaluation"


def report(out: Path, results: dict[str, dict[str, Any]], seeds: int, points: list[int], ablation: list[int],
           baseline: dict[str, Any] | None, scale: list[int]) -> str:
    lines = ["# Learned baselines", "", "Success %; BC (ours): mean ± standard error over seeds. Train: episodes trained on; "
             "Train (unseen): a fresh sample of the train distribution. BC trains with `langbench train`'s defaults.", ""]
    table = [results[f"bc-{FULL}-s{seed}"] for seed in range(seeds) if f"bc-{FULL}-s{seed}" in results]
    lines += [f"## BC on 150,000 episodes ({len(table)}/{seeds} seeds{', ' + _minutes(table) if table else ''})", "",
              "| | " + " | ".join(TITLES[c] for c in COLUMNS) + " |", "|---|" + "---|" * len(COLUMNS)]
    lines.append("| BC (ours) | " + " | ".join(_cell([r["success"][c] for r in table if c in r["success"]]) for c in COLUMNS) + " |")
    tuned = results.get(f"ppo-from-bc-{FULL}-s0")
    if tuned:
        title = f"PPO from BC seed 0, {tuned['settings']['steps']:,} env steps (ours)"
        lines.append(f"| {title} | " + " | ".join(_cell([tuned["success"][c]]) if c in tuned["success"] else "-" for c in COLUMNS) + " |")
    for name, row in PAPER.items():
        lines.append(f"| {name} (paper) | " + " | ".join(str(row.get(c, "-")) for c in COLUMNS) + " |")
    kept = [results[f"ablation-{p}-{v}"] for p in ablation for v in ABLATION if f"ablation-{p}-{v}" in results]
    aggregates = ("total", "behavior_generalization", "paraphrastic_robustness")  # over the few splits evaluated: not the paper's
    measured = [c for c in COLUMNS if c not in aggregates and any(c in r["success"] for r in kept)]
    lines += ["", f"## Ablation: BC without each part of the episode policy (one seed{', ' + _minutes(kept) if kept else ''})", "",
              "| train episodes | policy | epochs | " + " | ".join(TITLES[c] for c in measured) + " |", "|---|---|---|" + "---|" * len(measured)]
    for point in ablation:
        for variant, title in ABLATION_TITLES.items():
            result = results.get(f"ablation-{point}-{variant}")
            cells = [str(len(result["metrics"])) if result else "-"] + [_cell([result["success"][c]]) if result and c in result["success"]
                                                                       else "not yet measured" for c in measured]
            lines.append(f"| {point:,} | {title} | " + " | ".join(cells) + " |")
    curve = [results[f"{a}-{p}-s0"] for p in points for a in ("bc", "ppo") if f"{a}-{p}-s0" in results]
    lines += ["", f"## Data efficiency (one seed a point{', ' + _minutes(curve) if curve else ''})", "",
              "PPO is train --algo ppo (learn/ppo.py, the bag policy): invalid skills are masked (TokenObservation.action_masks).", "",
              "| train episodes | BC epochs | BC Total | BC Train (unseen) | PPO Total | PPO Train (unseen) |", "|---|---|---|---|---|---|"]
    for point in points:
        bc = results.get(f"bc-{point}-s0")
        cells = [str(len(bc["metrics"])) if bc else "-"]
        for algo in ("bc", "ppo"):
            result = results.get(f"{algo}-{point}-s0")
            cells += [_cell([result["success"][c]]) if result and c in result["success"] else "not yet measured" for c in ("total", "fresh")]
        lines.append(f"| {point:,} | " + " | ".join(cells) + " |")
    lines += ["", "## PPO at scale: from scratch on 150,000 episodes, one run continued from budget to budget (seed 0)", "",
              "| env steps | wall time (the run so far) | env steps/s (the run so far) | peak memory | Total | Train | Train (unseen) | Scene | Rephrasing |",
              "|---|---|---|---|---|---|---|---|---|"]
    spent = 0.0
    for steps in scale:
        result = results.get(f"ppo-scale-{steps}-s0")
        if result is None:
            lines.append(f"| {steps:,} | not yet measured | | | | | | | |")
            continue
        spent += result["seconds"]
        lines.append(f"| {steps:,} | {spent / 60:.1f} min | {steps / spent:,.0f} | {result['peak_mib'] / 1024:.1f} GiB | " +
                     " | ".join(_cell([result["success"][c]]) for c in ("total", "train", "fresh", "new_scenes", "rephrasing")) + " |")
    lines += ["", "## Costs (2 cores, shared)", ""]
    if baseline:
        lines.append(f"Baseline: the random agent's env.step, {baseline['random_env_steps_per_second']:,.0f} steps/s on one core. "
                     f"Replaying the stored plans into the step cache: {baseline['replay_episodes_per_second']:,.0f} episodes/s "
                     f"on one core ({baseline['steps_per_episode']:.2f} steps an episode).")
        if "agent_step_seconds" in baseline:
            step = baseline["agent_step_seconds"]
            lines.append("A learned agent's step (observation to skill), against the feed-forward sb3 policy's "
                         f"({1e3 * step['sb3']:.2f} ms, measured in the same run): " +
                         ", ".join(f"{name} {1e3 * step[name]:.2f} ms ({step[name] / step['sb3']:.2f}x)" for name in ("recurrent", "feedforward", "recurrent-scratch") if name in step) + ".")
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
        if result["settings"]["algo"] == "bc":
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
                budgets = {results[f"{algo}-{p}-s0"]["settings"].get("steps") for p, _ in measured} - {None}
                named = f"{label}, {budgets.pop() / 1e6:g}M env steps" if len(budgets) == 1 else label
                axis.plot([p for p, _ in measured], [100 * s for _, s in measured], marker="o", label=named)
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
    parser.add_argument("--part", action="append", choices=["costs", "ablation", "curve", "table", "finetune", "scale"],
                        help="[default: all, in this order]")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--points", default="500,2000,10000,50000,150000")
    parser.add_argument("--ablation-points", default="3000,30000")
    parser.add_argument("--ablation-splits", default="new_scenes,rephrasing", help="Splits the ablation evaluates besides the fresh sample [empty: all].")
    parser.add_argument("--ablation-variants", default=",".join(ABLATION), help="Which ablation runs to train [default: all].")
    parser.add_argument("--ppo-steps", type=int, default=10_000_000, help="PPO env steps at each curve point.")
    parser.add_argument("--scale-steps", default="10000000,50000000", help="--part scale: the budgets, one run continued from each to the next.")
    parser.add_argument("--finetune-steps", type=int, default=2_000_000, help="PPO env steps from the seed-0 BC run (--part finetune).")
    parser.add_argument("--eval-episodes", type=int, default=100)
    parser.add_argument("--report-only", action="store_true", help="Rewrite learn.md and curve.png from the kept results only.")
    args = parser.parse_args()
    parts = args.part or ["costs", "ablation", "curve", "table", "finetune", "scale"]
    scale = [int(s) for s in args.scale_steps.split(",") if s]
    points = [int(p) for p in args.points.split(",")]
    ablation = [int(p) for p in args.ablation_points.split(",") if p]
    ablation_splits = tuple(s for s in args.ablation_splits.split(",") if s)
    (args.out / "results").mkdir(parents=True, exist_ok=True)
    baseline_file = args.out / "results" / "baseline.json"
    if "costs" in parts and not args.report_only:
        rate, per_episode = replay_rate(args.data)
        _write(baseline_file, json.dumps({"random_env_steps_per_second": random_step_rate(args.data), "replay_episodes_per_second": rate,
                                          "steps_per_episode": per_episode, "agent_step_seconds": agent_step_seconds(args.fresh)}))
    baseline = json.loads(baseline_file.read_text()) if baseline_file.exists() else None
    if not args.report_only:
        for point in ablation if "ablation" in parts else ():
            for variant in args.ablation_variants.split(","):
                settings = ABLATION[variant]
                run_once(args.out, f"ablation-{point}-{variant}", {"algo": "bc", "seed": 0, "episodes": point, **settings}, args.data,
                         args.fresh, args.eval_episodes, ablation_splits)
        for point in points if "curve" in parts else ():
            for algo, budget in (("bc", {}), ("ppo", {"steps": args.ppo_steps})):
                run_once(args.out, f"{algo}-{point}-s0", {"algo": algo, "seed": 0, "episodes": point, **budget}, args.data, args.fresh,
                         args.eval_episodes)
        for seed in range(args.seeds) if "table" in parts else ():
            run_once(args.out, f"bc-{FULL}-s{seed}", {"algo": "bc", "seed": seed, "episodes": FULL}, args.data, args.fresh, args.eval_episodes)
        if "finetune" in parts:  # the episode policy by PPO on the reward, from BC's weights (learn/ppo_episode.py)
            run_once(args.out, f"ppo-from-bc-{FULL}-s0", {"algo": "ppo", "seed": 0, "episodes": FULL, "steps": args.finetune_steps,
                                                       "init": str(args.out / "runs" / f"bc-{FULL}-s0")}, args.data, args.fresh, args.eval_episodes)
        for steps in scale if "scale" in parts else ():  # PPO from scratch past the curve's budget: each budget continues the last
            run_once(args.out, f"ppo-scale-{steps}-s0", {"algo": "ppo", "seed": 0, "episodes": FULL, "steps": steps}, args.data, args.fresh,
                     args.eval_episodes, run="ppo-scale-s0")
    results = {path.stem: json.loads(path.read_text()) for path in sorted((args.out / "results").glob("*-*.json")) if path.stem != "baseline"}
    print(report(args.out, results, args.seeds, points, ablation, baseline, scale))


if __name__ == "__main__":
    main()
