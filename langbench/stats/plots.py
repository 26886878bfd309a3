"""PNG figures like the paper's: mean tokens per instruction per dataset; word, noun and verb frequencies."""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import TYPE_CHECKING

from langbench.errors import LangbenchError
from langbench.files import written_aside
from langbench.stats.counts import DatasetStats, top
from langbench.stats.summary import ordered

if TYPE_CHECKING:
    from matplotlib.figure import Figure

BARS = 25  # words shown in a frequency figure
FIGURES = ("tokens_per_instruction.png", "word_frequency.png", "noun_frequency.png", "verb_frequency.png")


def _pyplot():  # type: ignore[no-untyped-def]
    """pyplot on the Agg backend: figures are written to files, never shown."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def frequency_figure(counts: Counter[str], title: str) -> "Figure":
    """Bars of the most frequent words."""
    shown = top(counts, BARS)
    figure, axes = _pyplot().subplots(figsize=(10, 4))
    axes.bar([word for word, _ in shown], [n for _, n in shown], color="#4c72b0")
    axes.set_title(title)
    axes.set_ylabel("occurrences")
    axes.tick_params(axis="x", labelrotation=70)
    figure.tight_layout()
    return figure


def tokens_figure(stats: DatasetStats) -> "Figure":
    """Bars of mean tokens per instruction, one per split in evaluate's order; the title fits the figure."""
    splits = [stats.splits[name] for name in ordered(stats.splits)]
    figure, axes = _pyplot().subplots(figsize=(max(6.5, 1.1 * len(splits) + 2), 4.5))
    means = [sum(k * n for k, n in s.token_lengths.items()) / max(1, s.episodes) for s in splits]
    axes.bar([s.split for s in splits], means, color="#dd8452")
    axes.set_title(f"Average tokens per instruction\n(tokenizer: {stats.tokenizer.name})", fontsize=11)
    axes.set_ylabel("tokens")
    axes.tick_params(axis="x", labelrotation=30)
    for label in axes.get_xticklabels():
        label.set_horizontalalignment("right")
    figure.tight_layout()
    return figure


def write_figures(stats: DatasetStats, directory: Path) -> list[Path]:
    """Write the four figures (all splits pooled for the frequencies) and return their paths."""
    plt = _pyplot()
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise LangbenchError(f"cannot create the figure directory ({exc.strerror})", directory) from None
    pooled_words: Counter[str] = Counter()
    pooled_nouns: Counter[str] = Counter()
    pooled_verbs: Counter[str] = Counter()
    for split in stats.splits.values():
        pooled_words.update(split.content_words())
        pooled_nouns.update(split.nouns(stats.catalogue))
        pooled_verbs.update(split.verbs())
    figures = [
        tokens_figure(stats),
        frequency_figure(pooled_words, "Word frequency (function words left out)"),
        frequency_figure(pooled_nouns, "Noun frequency"),
        frequency_figure(pooled_verbs, "Verb frequency"),
    ]
    paths = [directory / name for name in FIGURES]
    for figure, path in zip(figures, paths):
        with written_aside(path) as temporary:
            figure.savefig(temporary, dpi=120)
        plt.close(figure)
    return paths
