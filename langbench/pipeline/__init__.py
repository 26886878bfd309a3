"""Split definitions, seeds, the per-shard episode factory and the executors that run it."""
