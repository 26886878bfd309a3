"""Generation throughput: episodes/s with 1 and 2 workers (baseline: 1 worker), the projected wall time
of the whole benchmark, peak RSS per worker, and where the per-episode time goes.

    python bench/generate.py [--episodes 800] [--full] [--baseline /path/to/other/checkout] [--json]

--baseline measures another checkout of langbench (say the one before rest poses) in a subprocess right
after, and prints both side by side with ratios, so a loaded machine inflates both alike.
--full generates the whole benchmark (150,000 train + 10 x 100 evaluation) into a temporary directory
and reports its measured wall time instead of the projection.
"""

from __future__ import annotations

import argparse
import cProfile
import json
import os
import pstats
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

try:  # the split table, below the generator
    from langbench.episodes.splits import SplitSpec, load_splits
except ImportError:  # a --baseline checkout from before it moved out of pipeline/
    from langbench.pipeline.splits import SplitSpec, load_splits  # type: ignore[no-redef]

try:  # the shard function in its own module, generate_split taking settings
    from langbench.pipeline.generate import DEFAULT_SHARD_SIZE, GenerateSettings, generate_split, prepare_split
    from langbench.pipeline.shard import ShardJob, make_shard

    SHARD_MODULE = "langbench.pipeline.shard"

    def run_split(spec: SplitSpec, directory: Path, episodes: int, seed: int, workers: int, shard_size: int = DEFAULT_SHARD_SIZE) -> None:
        generate_split(GenerateSettings(spec, episodes, seed, shard_size=shard_size, workers=workers), directory)
except ImportError:  # a --baseline checkout from before pipeline/generate.py was split by job
    from langbench.pipeline.generate import DEFAULT_SHARD_SIZE, ShardJob, generate_split, make_shard, prepare_split  # type: ignore[attr-defined,no-redef]

    SHARD_MODULE = "langbench.pipeline.generate"

    def run_split(spec: SplitSpec, directory: Path, episodes: int, seed: int, workers: int, shard_size: int = DEFAULT_SHARD_SIZE) -> None:
        generate_split(spec, directory, episodes, seed=seed, workers=workers, shard_size=shard_size)  # type: ignore[call-arg,arg-type]

TARGET_SECONDS = 300.0
TARGET_RSS_MIB = 500.0
STAGES = {  # label -> (part of the path of the file the function is in, function name); "~" marks a C function of pybullet
    "drafting (all)": ("pipeline/factory.py", "draft_episode"),
    "  grounding": ("grounding/bind.py", "ground_template"),
    "  object placement": ("scenes/placement.py", "propose"),
    "    rest pose draws": ("scenes/rest.py", "draw"),
    "physics settling (all)": ("langbench/scenes/", "settle_scenes"),  # placement.py before rest poses, settling.py now
    "  deciding what to simulate": ("scenes/settling.py", "needs_settling"),
    "  pybullet stepSimulation": ("~", "<built-in method pybullet.stepSimulation>"),
    "  pybullet createMultiBody": ("~", "<built-in method pybullet.createMultiBody>"),
    "  pybullet resetSimulation": ("~", "<built-in method pybullet.resetSimulation>"),
    "finishing (all)": ("pipeline/factory.py", "finish_episode"),
    "  planning": ("planning/solve.py", "solve"),
    "    pyperplan A* search": ("a_star.py", "astar_search"),
    "shard encoding": ("episodes/shards.py", "encode_shard"),
}


def _cpu_seconds() -> tuple[float, float]:
    """CPU seconds (user + system) used so far by this process and by its reaped children."""
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime, children.ru_utime + children.ru_stime


def rate(workers: int, episodes: int, shard_size: int, root: Path) -> tuple[float, float, float]:
    """Steady-state episodes/s, and CPU ms per episode in this process (the driver) and in workers: the world
    and the instruction schedule are built before the clock starts. CPU time does not grow when other
    programs share the cores, so it shows whether two workers do more work than one where wall time cannot."""
    spec = load_splits()["train"]
    prepare_split(spec, 1, episodes)
    own, children = _cpu_seconds()
    started = time.perf_counter()
    run_split(spec, root / f"w{workers}", episodes, seed=1, workers=workers, shard_size=shard_size)
    wall = time.perf_counter() - started
    own_after, children_after = _cpu_seconds()
    return episodes / wall, 1000 * (own_after - own) / episodes, 1000 * (children_after - children) / episodes


def profile(episodes: int) -> dict[str, float]:
    """ms per episode of each stage under cProfile (which inflates small Python calls), plus 'whole' and 'pybullet'."""
    spec = load_splits()["train"]
    make_shard(ShardJob(spec, 2, 0, 5, 0, 5 + episodes))  # warm the per-process world
    profiler = cProfile.Profile()
    profiler.enable()
    make_shard(ShardJob(spec, 2, 1, episodes, 5, 5 + episodes))
    profiler.disable()
    stats = pstats.Stats(profiler).stats  # type: ignore[attr-defined]
    costs = {"whole": max(entry[3] for key, entry in stats.items() if key[2] == "make_shard")}
    for label, (where, function) in STAGES.items():
        costs[label] = sum(entry[3] for key, entry in stats.items() if (key[0] == where if where == "~" else where in key[0]) and key[2] == function)
    costs["every pybullet call"] = sum(entry[2] for key, entry in stats.items() if key[0] == "~" and key[2].startswith("<built-in method pybullet."))
    return {label: 1000 * seconds / episodes for label, seconds in costs.items()}


TIMED = {  # label -> (module, name it is called by): wrapped with a clock, no profiler overhead
    "drafting (all)": (SHARD_MODULE, "draft_episode"),
    "  grounding": ("langbench.pipeline.factory", "ground_template"),
    "  object placement": ("langbench.pipeline.factory", "propose"),
    "physics settling (all)": (SHARD_MODULE, "settle_scenes"),
    "finishing (all)": (SHARD_MODULE, "finish_episode"),
    "  planning": ("langbench.pipeline.factory", "solve"),
    "shard encoding": (SHARD_MODULE, "encode_shard"),
}


def timed_stages(episodes: int) -> dict[str, float]:
    """ms per episode of each stage measured with perf_counter around the calls (no profiler), plus 'whole'."""
    import importlib

    spent: dict[str, float] = dict.fromkeys(TIMED, 0.0)
    originals = []
    for label, (module_name, name) in TIMED.items():
        module = importlib.import_module(module_name)
        original = getattr(module, name)
        originals.append((module, name, original))

        def timed(*args, _original=original, _label=label, **kwargs):  # type: ignore[no-untyped-def]
            started = time.perf_counter()
            try:
                return _original(*args, **kwargs)
            finally:
                spent[_label] += time.perf_counter() - started
        setattr(module, name, timed)
    try:
        spec = load_splits()["train"]
        make_shard(ShardJob(spec, 3, 0, 5, 0, 5 + episodes))  # warm the per-process world
        spent.update(dict.fromkeys(TIMED, 0.0))
        started = time.perf_counter()
        make_shard(ShardJob(spec, 3, 1, episodes, 5, 5 + episodes))
        whole = time.perf_counter() - started
    finally:
        for module, name, original in originals:
            setattr(module, name, original)
    return {"whole": 1000 * whole / episodes, **{label: 1000 * seconds / episodes for label, seconds in spent.items()}}


def measure(episodes: int) -> dict[str, object]:
    shard_size = max(1, episodes // 8)
    with tempfile.TemporaryDirectory() as temporary:
        root = Path(temporary)
        one, cpu_one, _ = rate(1, episodes, shard_size, root)
        rss_one = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        two, cpu_driver, cpu_workers = rate(2, episodes, shard_size, root)
        rss_workers = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    return {"one": one, "two": two, "rss_one": rss_one, "rss_workers": rss_workers, "load": os.getloadavg(),
            "cpu_one": cpu_one, "cpu_driver": cpu_driver, "cpu_workers": cpu_workers, "timed": timed_stages(min(episodes, 1000)),
            "stages": profile(min(episodes, 300))}


def report(result: dict, baseline: dict | None) -> None:
    total = sum(spec.episodes for spec in load_splits().values())
    def versus(key: str) -> str:
        return f"   baseline {baseline[key]:8.1f}  ({result[key] / baseline[key]:.2f}x)" if baseline else ""
    print(f"load average (1, 5, 15 min) while measuring: {', '.join(f'{v:.1f}' for v in result['load'])} on {os.cpu_count()} cores")
    print(f"train episodes/s, 1 worker:   {result['one']:8.1f}{versus('one')}")
    print(f"train episodes/s, 2 workers:  {result['two']:8.1f}{versus('two')}   scaling {result['two'] / result['one']:.2f}x of 1 worker")
    if "cpu_one" in result:
        print(f"CPU ms per episode: 1 worker {result['cpu_one']:.2f}; 2 workers {result['cpu_workers']:.2f} in the workers "
              f"+ {result['cpu_driver']:.2f} in the driver ({(result['cpu_workers'] + result['cpu_driver']) / result['cpu_one']:.2f}x "
              f"the 1-worker CPU: at 1.0x or less two workers add no work, and on 2 free cores scale by about 2x)")
    print(f"peak RSS: 1-worker process {result['rss_one']:.0f} MiB, largest worker {result['rss_workers']:.0f} MiB "
          f"({result['rss_workers'] / TARGET_RSS_MIB:.2f}x the {TARGET_RSS_MIB:.0f} MiB target)")
    projected = total / result["two"]
    print(f"whole benchmark ({total} episodes), projected at the 2-worker rate: {projected:.0f} s ({projected / TARGET_SECONDS:.2f}x the 5 min target)")
    ideal = total / (2 * result["one"])
    print(f"  at twice the 1-worker rate (2 cores to ourselves): {ideal:.0f} s ({ideal / TARGET_SECONDS:.2f}x the target)")
    timed = result["timed"]
    print(f"\nwhere the time goes, clocked without a profiler (train, 1 process, {timed['whole']:.2f} ms/episode"
          + (f"; baseline {baseline['timed']['whole']:.2f}" if baseline and "timed" in baseline else "") + "):")
    for label in TIMED:
        before = f"   baseline {baseline['timed'][label]:7.2f}" if baseline and "timed" in baseline else ""
        print(f"  {label:<30} {timed[label]:7.2f} ms/episode  {100 * timed[label] / timed['whole']:5.1f} %{before}")
    stages = result["stages"]
    print(f"\nwhere the time goes (train episodes under cProfile, {stages['whole']:.2f} ms/episode"
          + (f"; baseline {baseline['stages']['whole']:.2f}" if baseline else "") + "):")
    for label in [*STAGES, "every pybullet call"]:
        before = f"   baseline {baseline['stages'].get(label, 0.0):7.2f}" if baseline else ""
        print(f"  {label:<30} {stages[label]:7.2f} ms/episode  {100 * stages[label] / stages['whole']:5.1f} %{before}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=800)
    parser.add_argument("--full", action="store_true")
    parser.add_argument("--baseline", type=Path, help="another langbench checkout to measure in the same run")
    parser.add_argument("--json", action="store_true", help="print the measurements as JSON")
    args = parser.parse_args()
    result = measure(args.episodes)  # first: the workers' peak RSS counts every child reaped so far
    if args.json:
        print(json.dumps(result))
        return
    baseline = None
    if args.baseline is not None:
        environment = {**os.environ, "PYTHONPATH": str(args.baseline.resolve())}
        run = subprocess.run([sys.executable, __file__, "--episodes", str(args.episodes), "--json"], env=environment,
                             capture_output=True, text=True, check=True)
        baseline = json.loads(run.stdout.strip().splitlines()[-1])
        print(f"baseline: {args.baseline} (measured right after, in a subprocess)")
    report(result, baseline)
    if args.full:
        total = sum(spec.episodes for spec in load_splits().values())
        with tempfile.TemporaryDirectory() as temporary:
            started = time.perf_counter()
            for spec in load_splits().values():
                run_split(spec, Path(temporary) / spec.name, spec.episodes, seed=0, workers=2)
            wall = time.perf_counter() - started
        print(f"whole benchmark ({total} episodes), measured: {wall:.0f} s ({wall / TARGET_SECONDS:.2f}x the 5 min target)")
    sys.stdout.flush()


if __name__ == "__main__":
    main()
