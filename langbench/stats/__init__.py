"""Statistics of a dataset per split: instruction lengths in words and tokens, vocabulary, parts of speech, plans, objects."""

from langbench.stats.counts import DatasetStats, SplitCounter, dataset_stats

__all__ = ["DatasetStats", "SplitCounter", "dataset_stats"]
