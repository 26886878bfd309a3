"""Episode and Manifest schemas, the gzip JSONL shard writer and reader, the symbolic view of an episode."""

from langbench.episodes.schema import Episode, Manifest, ObjectState, ReceptacleState, ShardInfo, SplitMix
from langbench.episodes.shards import read_manifest, read_shard, write_manifest, write_shard

__all__ = [
    "Episode", "Manifest", "ObjectState", "ReceptacleState", "ShardInfo", "SplitMix",
    "read_manifest", "read_shard", "write_manifest", "write_shard",
]
