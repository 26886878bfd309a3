"""The dataset layer, below the generator: what a dataset is on disk and how every reader opens it.

schema (Episode, Manifest), names (file names, episode ids, shard sizes), shards (gzip JSONL and
manifest.json), splits (data/splits.yaml: the split table), card (what an export records about itself),
arrow and parquet (an export's files; pyarrow is imported only where one is read or written),
discovery and reader (open a split, a dataset root or an export alike), symbolic (an episode as facts).
pipeline, env, stats, validate and export import from here; nothing here imports any of them.
"""

from langbench.episodes.schema import Episode, Manifest, ObjectState, ReceptacleState, ShardInfo, SplitMix
from langbench.episodes.shards import read_manifest, read_shard, write_manifest, write_shard

__all__ = [
    "Episode", "Manifest", "ObjectState", "ReceptacleState", "ShardInfo", "SplitMix",
    "read_manifest", "read_shard", "write_manifest", "write_shard",
]
