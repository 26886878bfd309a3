"""Benchmark `langbench export`: time and size against the JSONL shards, and loading a split with `datasets`.

Generates real episodes (--real-train in train, --real-eval in each evaluation split) and
replicates them (fresh episode ids) into a benchmark-shaped dataset: a train split of --episodes
episodes and every evaluation split at its size of 100, in shards of 500. Then, in the same run:
  size      the Parquet files against the gzip JSONL shards they were exported from, on the real
            episodes only (replicas repeat, which Parquet's dictionaries compress unfairly well)
  export    export_dataset (Parquet + card with stats + Croissant checked by mlcroissant), against
            the baseline of rewriting the same shards as JSONL (read_shard + write_shard); best of
            --repeats alternated runs of each
  load      one evaluation split and the train split with datasets.load_dataset on the export
            (cold: Arrow cache built; warm: cache reused; then every row iterated) against
            our own reader (read_shard of every shard into Episode objects)

    python bench/export.py                   # 20,000 train episodes
    python bench/export.py --episodes 150000  # the full train split's size
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

os.environ["HF_DATASETS_OFFLINE"] = "1"
os.environ["HF_HUB_OFFLINE"] = "1"

import datasets  # noqa: E402

from langbench.episodes import Episode, read_manifest, read_shard, write_manifest, write_shard  # noqa: E402
from langbench.episodes.names import DEFAULT_SHARD_SIZE as SHARD, episode_id, shard_file_name  # noqa: E402
from langbench.export.publish import export_dataset  # noqa: E402
from langbench.pipeline.generate import GenerateSettings, generate_split  # noqa: E402
from langbench.episodes.splits import load_splits  # noqa: E402
from langbench.stats import dataset_stats  # noqa: E402

EVAL_EPISODES = 100


def replicate(seed_dir: Path, out: Path, episodes: int) -> None:
    """A split of `episodes` episodes made of copies of the seed split's episodes, each with its own id."""
    manifest = read_manifest(seed_dir)
    originals = [e for shard in manifest.shards for e in read_shard(seed_dir / shard.file)]
    out.mkdir(parents=True)
    shards = []
    for index in range(0, episodes, SHARD):
        batch = [originals[k % len(originals)].model_copy(update={"episode_id": episode_id(manifest.split, index // SHARD, k - index)})
                 for k in range(index, min(episodes, index + SHARD))]
        shards.append(write_shard(out / shard_file_name(manifest.split, index // SHARD), batch))
    write_manifest(out, manifest.model_copy(update={"episodes": episodes, "shard_size": SHARD, "shards": shards}))


def timed(work: Callable[[], object]) -> tuple[float, object]:
    started = time.perf_counter()
    result = work()
    return time.perf_counter() - started, result


def rewrite_jsonl(source: Path, out: Path) -> None:
    """The baseline: read every shard and write it again as gzip JSONL with its manifest."""
    for split_dir in sorted(p for p in source.iterdir() if p.is_dir()):
        manifest = read_manifest(split_dir)
        (out / split_dir.name).mkdir(parents=True)
        shards = [write_shard(out / split_dir.name / s.file, list(read_shard(split_dir / s.file))) for s in manifest.shards]
        write_manifest(out / split_dir.name, manifest.model_copy(update={"shards": shards}))


def our_reader(split_dir: Path) -> list[Episode]:
    return [e for shard in read_manifest(split_dir).shards for e in read_shard(split_dir / shard.file)]


def with_datasets(exported: Path, split: str, cache: Path) -> tuple[float, float, float]:
    """Seconds for a cold load (Arrow cache built), a warm load, and iterating every row of the warm one."""
    cold, _ = timed(lambda: datasets.load_dataset(str(exported), split, split=split, cache_dir=str(cache)))
    warm, loaded = timed(lambda: datasets.load_dataset(str(exported), split, split=split, cache_dir=str(cache)))
    rows, _ = timed(lambda: sum(1 for _ in loaded))  # type: ignore[attr-defined]
    return cold, warm, rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=20_000, help="train episodes (150,000 is the full split)")
    parser.add_argument("--repeats", type=int, default=2, help="timings of export and baseline, best kept")
    parser.add_argument("--real-train", type=int, default=500, help="real train episodes generated (one shard)")
    parser.add_argument("--real-eval", type=int, default=EVAL_EPISODES, help="real episodes generated per evaluation split")
    args = parser.parse_args()
    datasets.disable_progress_bars()
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        splits = load_splits()
        real, source = work / "real", work / "source"
        for spec in splits.values():
            real_episodes = args.real_train if spec.name == "train" else args.real_eval
            generate_split(GenerateSettings(spec, episodes=real_episodes, seed=0, workers=1, shard_size=SHARD), real / spec.name)
            replicate(real / spec.name, source / spec.name, args.episodes if spec.name == "train" else EVAL_EPISODES)
        export_dataset(real, work / "real-exported")
        for label, names in (("train", ["train"]), ("evaluation splits", [n for n in splits if n != "train"])):
            jsonl = sum(p.stat().st_size for n in names for p in (real / n).glob("*.jsonl.gz"))
            parquet = sum(p.stat().st_size for n in names for p in (work / "real-exported" / n).glob("*.parquet"))
            count = sum(read_manifest(real / n).episodes for n in names)
            print(f"size of real {label} ({count:,} episodes): parquet {parquet / 1e6:.3f} MB, gzip jsonl {jsonl / 1e6:.3f} MB, "
                  f"ratio {parquet / jsonl:.2f}x")
        total = sum(read_manifest(p).episodes for p in source.iterdir())
        jsonl_bytes = sum(p.stat().st_size for p in source.glob("*/*.jsonl.gz"))

        baselines, exports = [], []
        for _ in range(args.repeats):  # alternated, best of each: the machine is shared, so noise is one-sided
            shutil.rmtree(work / "rewritten", ignore_errors=True)
            baselines.append(timed(lambda: rewrite_jsonl(source, work / "rewritten"))[0])
            exports.append(timed(lambda: export_dataset(source, work / "exported", statistics=lambda: dataset_stats(source).to_json()["splits"]))[0])
        baseline, export_seconds = min(baselines), min(exports)
        print(f"replicated dataset: {total:,} episodes in {len(splits)} splits, {jsonl_bytes / 1e6:.1f} MB of gzip JSONL")
        print(f"export {export_seconds:.2f} s against rewriting the JSONL shards (baseline) {baseline:.2f} s: "
              f"ratio {export_seconds / baseline:.2f}x")

        for split in ("new_scenes", "train"):
            ours, episodes = timed(lambda: our_reader(source / split))
            cold, warm, rows = with_datasets(work / "exported", split, work / f"hf-cache-{split}")
            count = len(episodes)  # type: ignore[arg-type]
            print(f"load {split} ({count:,} episodes): our reader (baseline) {ours:.2f} s; datasets cold {cold:.2f} s "
                  f"({cold / ours:.2f}x), warm {warm:.2f} s ({warm / ours:.2f}x), warm + every row {warm + rows:.2f} s "
                  f"({(warm + rows) / ours:.2f}x)")


if __name__ == "__main__":
    main()
