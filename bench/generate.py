"""Generation throughput: episodes/s with 1 and 2 workers (baseline: 1 worker), the projected wall time
of the whole benchmark, peak RSS per worker, and where the per-episode time goes.

    python bench/generate.py [--episodes 400] [--full]

--full generates the whole benchmark (150,000 train + 10 x 100 evaluation) into a temporary directory
and reports its measured wall time instead of the projection.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import resource
import sys
import tempfile
import time
from pathlib import Path

from langbench.pipeline.generate import ShardJob, generate_split, make_shard, prepare_split
from langbench.pipeline.splits import load_splits

TARGET_SECONDS = 300.0
TARGET_RSS_MIB = 500.0
STAGES = {  # label -> (file the function is in, function name); "~" marks a C function of pybullet
    "drafting (all)": ("pipeline/factory.py", "draft_episode"),
    "  grounding": ("grounding/bind.py", "ground_template"),
    "  object placement": ("scenes/placement.py", "propose"),
    "physics settling (all)": ("scenes/placement.py", "settle_scenes"),
    "  pybullet stepSimulation": ("~", "<built-in method pybullet.stepSimulation>"),
    "  pybullet createMultiBody": ("~", "<built-in method pybullet.createMultiBody>"),
    "  pybullet resetSimulation": ("~", "<built-in method pybullet.resetSimulation>"),
    "finishing (all)": ("pipeline/factory.py", "finish_episode"),
    "  planning": ("planning/solve.py", "solve"),
    "    pyperplan A* search": ("a_star.py", "astar_search"),
    "shard encoding": ("episodes/shards.py", "encode_shard"),
}


def rate(workers: int, episodes: int, shard_size: int, root: Path) -> float:
    """Steady-state episodes/s: the world and the instruction schedule are built before the clock starts."""
    spec = load_splits()["train"]
    prepare_split(spec, 1, episodes)
    started = time.perf_counter()
    generate_split(spec, root / f"w{workers}", episodes, seed=1, workers=workers, shard_size=shard_size)
    return episodes / (time.perf_counter() - started)


def profile(episodes: int) -> None:
    spec = load_splits()["train"]
    make_shard(ShardJob(spec, 2, 0, 5, 0, 5 + episodes))  # warm the per-process world
    profiler = cProfile.Profile()
    profiler.enable()
    make_shard(ShardJob(spec, 2, 1, episodes, 5, 5 + episodes))
    profiler.disable()
    stats = pstats.Stats(profiler)
    whole = max(entry[3] for key, entry in stats.stats.items() if key[2] == "make_shard")  # type: ignore[attr-defined]
    print(f"\nwhere the time goes ({episodes} train episodes, {1000 * whole / episodes:.1f} ms/episode):")
    for label, (where, function) in STAGES.items():
        cumulative = sum(
            entry[3] for key, entry in stats.stats.items()  # type: ignore[attr-defined]
            if key[0].endswith(where) and key[2] == function
        )
        print(f"  {label:<28} {1000 * cumulative / episodes:7.2f} ms/episode  {100 * cumulative / whole:5.1f} %")
    pybullet = sum(
        entry[2] for key, entry in stats.stats.items()  # type: ignore[attr-defined]
        if key[0] == "~" and key[2].startswith("<built-in method pybullet.")
    ) / episodes
    total = sum(spec.episodes for spec in load_splits().values())
    floor = total * pybullet / 2
    print(f"  {'every pybullet call':<28} {1000 * pybullet:7.2f} ms/episode  {100 * pybullet * episodes / whole:5.1f} %")
    print(f"pybullet's own time alone for the whole benchmark on 2 workers: {floor:.0f} s "
          f"({floor / TARGET_SECONDS:.2f}x the 5 min target)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=800)
    parser.add_argument("--full", action="store_true")
    args = parser.parse_args()
    shard_size = max(1, args.episodes // 8)
    with tempfile.TemporaryDirectory() as temporary:
        root = Path(temporary)
        one = rate(1, args.episodes, shard_size, root)
        rss_one = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        two = rate(2, args.episodes, shard_size, root)
        rss_workers = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
        print(f"train episodes/s, 1 worker (baseline): {one:8.1f}")
        print(f"train episodes/s, 2 workers:           {two:8.1f}   scaling {two / one:.2f}x of baseline")
        print(f"peak RSS: 1-worker process {rss_one:.0f} MiB, largest worker {rss_workers:.0f} MiB "
              f"({rss_workers / TARGET_RSS_MIB:.2f}x the {TARGET_RSS_MIB:.0f} MiB target)")
        total = sum(spec.episodes for spec in load_splits().values())
        if args.full:
            started = time.perf_counter()
            for spec in load_splits().values():
                generate_split(spec, root / "full" / spec.name, spec.episodes, seed=0, workers=2)
            wall = time.perf_counter() - started
            print(f"whole benchmark ({total} episodes), measured: {wall:.0f} s ({wall / TARGET_SECONDS:.2f}x the 5 min target)")
        else:
            projected = total / two
            print(f"whole benchmark ({total} episodes), projected at the 2-worker rate: {projected:.0f} s "
                  f"({projected / TARGET_SECONDS:.2f}x the 5 min target)")
    profile(min(args.episodes, 200))
    sys.stdout.flush()


if __name__ == "__main__":
    main()
