"""Benchmark `langbench stats`: episodes per second of the streaming fast path against the pydantic path.

Generates a few hundred real train episodes, replicates them (each copy with its own instruction,
so unique-instruction counting does real work) into a split of --episodes episodes in shards of
500, then times:
  baseline  dataset_stats(validated=True): every line parsed into the pydantic Episode
  fast      dataset_stats(): fields sliced from the bytes (ISA-L inflate), the path `langbench stats` uses
            (each shard checked against the manifest's sha256 and count first), and the same with verify=False
and the peak resident memory of the fast path over a tenth of the split and over all of it,
each in a fresh process, to show memory does not grow with the split.

    python bench/stats.py                 # 150,000 episodes (the full train split's size)
    python bench/stats.py --episodes 20000
"""

from __future__ import annotations

import argparse
import gzip
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import orjson

from langbench.episodes import Manifest, ShardInfo, read_manifest, write_manifest
from langbench.episodes.names import DEFAULT_SHARD_SIZE as SHARD, episode_id, shard_file_name
from langbench.episodes.shards import sha256_file
from langbench.pipeline.generate import GenerateSettings, generate_split
from langbench.episodes.splits import load_splits
from langbench.files import atomic_write
from langbench.stats import dataset_stats

BASELINE_EPISODES = 10_000


def replicate(seed_dir: Path, out: Path, episodes: int) -> None:
    """A split of `episodes` episodes made of copies of the seed episodes, numbered so instructions differ."""
    lines = [line for shard in read_manifest(seed_dir).shards for line in gzip.decompress((seed_dir / shard.file).read_bytes()).splitlines()]
    records = [orjson.loads(line) for line in lines]
    out.mkdir(parents=True)
    shards = []
    for index in range(0, episodes, SHARD):
        count = min(SHARD, episodes - index)
        body = bytearray()
        for k in range(index, index + count):
            record = dict(records[k % len(records)])
            record["episode_id"] = episode_id("train", index // SHARD, k - index)
            record["instruction"] = f"{record['instruction']} ({k // len(records)})"
            body += orjson.dumps(record, option=orjson.OPT_SORT_KEYS) + b"\n"
        path = out / shard_file_name("train", index // SHARD)
        atomic_write(path, gzip.compress(bytes(body), compresslevel=6, mtime=0))
        shards.append(ShardInfo(file=path.name, episodes=count, sha256=sha256_file(path), bytes=path.stat().st_size))
    write_manifest(out, Manifest(langbench_version="bench", split="train", seed=0, episodes=episodes, shard_size=SHARD,
                                 shards=shards, template_digest="bench", catalogue_digest="bench"))


def subset(full: Path, out: Path, episodes: int) -> Path:
    """A manifest over the first shards of `full` (the shard files are linked, not copied)."""
    manifest = read_manifest(full)
    shards = manifest.shards[: max(1, episodes // SHARD)]
    out.mkdir(parents=True)
    for shard in shards:
        (out / shard.file).symlink_to(full / shard.file)
    write_manifest(out, manifest.model_copy(update={"shards": shards, "episodes": sum(s.episodes for s in shards)}))
    return out


def rate(directory: Path, validated: bool, verify: bool = True) -> tuple[float, int]:
    started = time.perf_counter()
    result = dataset_stats(directory, validated=validated, verify=verify)
    seconds = time.perf_counter() - started
    episodes = result.splits["train"].episodes
    return episodes / seconds, episodes


def peak_memory_mb(directory: Path) -> float:
    """Peak RSS (VmHWM, Linux) of a fresh process that runs the fast path over `directory`.

    Not ru_maxrss: Linux carries the parent's high-water mark across fork and exec into it.
    """
    code = (
        "import sys; from pathlib import Path; from langbench.stats import dataset_stats; "
        "dataset_stats(Path(sys.argv[1])); "
        "print(next(int(l.split()[1]) for l in open('/proc/self/status') if l.startswith('VmHWM')) / 1024)"
    )
    return float(subprocess.run([sys.executable, "-c", code, str(directory)], check=True, capture_output=True, text=True).stdout.split()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=150_000)
    parser.add_argument("--seed-episodes", type=int, default=300)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as work:
        root = Path(work)
        generate_split(GenerateSettings(load_splits()["train"], episodes=args.seed_episodes, seed=0, workers=1, shard_size=100), root / "seed")
        replicate(root / "seed", root / "full", args.episodes)
        small = subset(root / "full", root / "small", min(BASELINE_EPISODES, args.episodes))
        tenth = subset(root / "full", root / "tenth", args.episodes // 10)
        baseline, n_small = rate(small, validated=True)
        fast_small, _ = rate(small, validated=False)
        fast_full, n_full = rate(root / "full", validated=False)
        unverified, _ = rate(root / "full", validated=False, verify=False)
        print(f"baseline (pydantic Episode per line), {n_small} episodes: {baseline:10,.0f} episodes/s")
        print(f"fast path (byte scan),               {n_small} episodes: {fast_small:10,.0f} episodes/s  ({fast_small / baseline:.1f}x baseline)")
        print(f"fast path (byte scan),               {n_full} episodes: {fast_full:10,.0f} episodes/s  ({fast_full / baseline:.1f}x baseline)")
        print(f"fast path, --no-verify,              {n_full} episodes: {unverified:10,.0f} episodes/s  "
              f"(checking sha256 and counts costs {unverified / fast_full - 1:.0%} of the verified path's rate)")
        low, high = peak_memory_mb(tenth), peak_memory_mb(root / "full")
        print(f"peak RSS: {low:.0f} MB over {args.episodes // 10} episodes, {high:.0f} MB over {args.episodes} ({high / low:.2f}x for 10x the episodes)")


if __name__ == "__main__":
    main()
