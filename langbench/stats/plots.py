"""PNG figures like the paper's: mean tokens per instruction per dataset; word, noun and verb frequencies."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

from langbench.errors import LangbenchError
from langbench.stats.counts import DatasetStats, top

BARS = 25  # words shown in a frequency figure
FIGURES = ("tokens_per_instruction.png", "word_frequency.png", "noun_frequency.png", "verb_frequency.png")


def _frequency_figure(counts: Counter[str], title: str, path: Path) -> None:
    import matplotlib.pyplot as plt

    shown = top(counts, BARS)
    figure, axes = plt.subplots(figsize=(10, 4))
    axes.bar([word for word, _ in shown], [n for _, n in shown], color="#4c72b0")
    axes.set_title(title)
    axes.set_ylabel("occurrences")
    axes.tick_params(axis="x", labelrotation=70)
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)


def write_figures(stats: DatasetStats, directory: Path) -> list[Path]:
    """Write the four figures (all splits pooled for the frequencies) and return their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise LangbenchError(f"cannot create the figure directory ({exc.strerror})", directory) from None
    paths = [directory / name for name in FIGURES]
    splits = list(stats.splits.values())
    figure, axes = plt.subplots(figsize=(max(4, 1.1 * len(splits) + 2), 4))
    means = [sum(k * n for k, n in s.token_lengths.items()) / max(1, s.episodes) for s in splits]
    axes.bar([s.split for s in splits], means, color="#dd8452")
    axes.set_title(f"Average tokens per instruction ({stats.tokenizer.name})")
    axes.set_ylabel("tokens")
    axes.tick_params(axis="x", labelrotation=30)
    figure.tight_layout()
    figure.savefig(paths[0], dpi=120)
    plt.close(figure)
    pooled_words: Counter[str] = Counter()
    pooled_nouns: Counter[str] = Counter()
    pooled_verbs: Counter[str] = Counter()
    for split in splits:
        pooled_words.update(split.content_words())
        pooled_nouns.update(split.nouns(stats.catalogue))
        pooled_verbs.update(split.verbs())
    _frequency_figure(pooled_words, "Word frequency (function words left out)", paths[1])
    _frequency_figure(pooled_nouns, "Noun frequency", paths[2])
    _frequency_figure(pooled_verbs, "Verb frequency", paths[3])
    return paths
