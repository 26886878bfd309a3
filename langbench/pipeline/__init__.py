"""The generator: seeds, the per-shard episode factory and the executors that run it (the split table it reads is episodes.splits)."""
