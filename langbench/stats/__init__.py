"""Counts over a dataset directory: episodes, distinct instructions, instruction lengths."""

from langbench.stats.counts import dataset_stats

__all__ = ["dataset_stats"]
