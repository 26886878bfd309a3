"""Planning speed: median milliseconds per episode of langbench's skill search against the obvious path,
unified-planning reading the exported PDDL and solving it with (a) pyperplan (A* + LM-cut) and (b) Fast
Downward (A* + LM-cut), on the same episodes; checks that all three find plans of the same length.

    python bench/planning.py [--per-split 20] [--dataset DIR] [--no-fast-downward]

Episodes come from every split (so every template family), --per-split of each, generated here unless
--dataset names a split directory or a dataset root. Needs the `planners` extra. Targets: 100x faster than (a), 50x faster than (b).
"""

from __future__ import annotations

import argparse
import collections
import itertools
import statistics
import sys
import tempfile
import time
from pathlib import Path

from unified_planning.io import PDDLReader
from unified_planning.shortcuts import OneshotPlanner, get_environment

from langbench.episodes import Episode
from langbench.episodes.symbolic import episode_goal, episode_symbols, initial_facts, type_members
from langbench.pddl import DomainModel
from langbench.pddl.export import dataset_episodes, domain_text, episode_problem, is_compiled, problem_texts
from langbench.pipeline.generate import GenerateSettings, generate_split
from langbench.episodes.splits import load_splits
from langbench.planning.solve import Verdict, solve
from langbench.world import Catalogue, load_catalogue

TARGETS = {"pyperplan": 100.0, "fast-downward": 50.0}
ENGINES = {"pyperplan": "pyperplan-opt", "fast-downward": "fast-downward-opt"}


def episodes_of(root: Path, per_split: int) -> list[Episode]:
    """The first `per_split` episodes of each split under `root` (streamed: a whole dataset never sits in memory)."""
    directories = [root] if (root / "manifest.json").exists() else sorted(p for p in root.iterdir() if (p / "manifest.json").exists())
    return [episode for directory in directories for episode in itertools.islice(dataset_episodes(directory), per_split)]


def ours(episode: Episode, catalogue: Catalogue) -> tuple[float, int]:
    """Seconds from the stored episode to a checked optimal plan, and its length."""
    started = time.perf_counter()
    result = solve(episode_goal(episode), initial_facts(episode), episode_symbols(episode), type_members(episode, catalogue))
    seconds = time.perf_counter() - started
    if result.verdict is not Verdict.SOLVED:
        raise SystemExit(f"{episode.episode_id}: {result.verdict.value}")
    return seconds, len(result.skills)


def theirs(engine: str, domain: Path, problem: Path, compiled: bool) -> tuple[float, int]:
    """Seconds to read the PDDL with unified-planning and solve it optimally, and the skill count."""
    started = time.perf_counter()
    parsed = PDDLReader().parse_problem(str(domain), str(problem))
    with OneshotPlanner(name=engine) as planner:
        plan = planner.solve(parsed).plan
    seconds = time.perf_counter() - started
    return seconds, len(plan.actions) - compiled


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--per-split", type=int, default=20)
    parser.add_argument("--dataset", type=Path, help="a split directory or a dataset root to read instead of generating")
    parser.add_argument("--no-fast-downward", action="store_true")
    args = parser.parse_args()
    get_environment().credits_stream = None
    catalogue = load_catalogue()
    with tempfile.TemporaryDirectory() as scratch:
        root = args.dataset
        if root is None:
            root = Path(scratch) / "data"
            for name, spec in load_splits().items():
                generate_split(GenerateSettings(spec, episodes=args.per_split, seed=1, workers=1, shard_size=args.per_split), root / name)
        episodes = episodes_of(root, args.per_split)
        families = collections.Counter(e.family for e in episodes)
        print(f"{len(episodes)} episodes over {len(families)} template families")
        model = DomainModel(catalogue)
        pddl = Path(scratch) / "pddl"
        pddl.mkdir()
        shared = pddl / "domain.pddl"
        shared.write_text(domain_text(model))
        engines = ["pyperplan"] + ([] if args.no_fast_downward else ["fast-downward"])
        times: dict[str, list[float]] = {"langbench": [], **{name: [] for name in engines}}
        disagreements = 0
        for count, episode in enumerate(episodes, start=1):
            if count % 50 == 0:
                print(f"  {count} / {len(episodes)}", file=sys.stderr)
            seconds, length = ours(episode, catalogue)
            times["langbench"].append(seconds)
            problem = episode_problem(model, episode, catalogue)
            own, text = problem_texts(problem)
            domain = shared
            if own is not None:
                domain = pddl / f"{episode.episode_id}.domain.pddl"
                domain.write_text(own)
            problem_path = pddl / f"{episode.episode_id}.pddl"
            problem_path.write_text(text)
            for name in engines:
                seconds, other = theirs(ENGINES[name], domain, problem_path, is_compiled(problem))
                times[name].append(seconds)
                if other != length:
                    disagreements += 1
                    print(f"  {episode.episode_id} ({episode.family}): langbench {length} steps, {name} {other}")
    median = {name: statistics.median(values) * 1000 for name, values in times.items()}
    print("median ms per episode: " + ", ".join(f"{name} {value:.3f}" for name, value in median.items()))
    for name in engines:
        ratio = median[name] / median["langbench"]
        verdict = "meets" if ratio >= TARGETS[name] else "MISSES"
        print(f"langbench is {ratio:,.0f}x faster than unified-planning + {name} ({verdict} the {TARGETS[name]:.0f}x target)")
    print(f"plan lengths: {len(episodes) * len(engines) - disagreements} agree, {disagreements} disagree")
    if disagreements:
        raise SystemExit(1)


if __name__ == "__main__":
    main()
