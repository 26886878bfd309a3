"""Streaming statistics of a dataset: one pass over the shards, per split, in bounded memory.

Lengths, plan lengths and object counts go into histograms (small integers), so mean, median
and p95 need no list of values; words go into one counter per split (bounded by the vocabulary).
Unique instructions are counted by 64-bit hash, so memory grows by one integer per distinct
instruction, never by the strings themselves.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from langbench.episodes import ShardInfo
from langbench.episodes.discovery import unlisted_split_directories
from langbench.episodes.names import MANIFEST, PARQUET_SUFFIX
from langbench.episodes.reader import dataset_splits, read_episodes, split_manifest, split_shards
from langbench.errors import ShardError
from langbench.stats.reader import EpisodeFacts, episode_facts, fast_facts, validated_facts
from langbench.stats.text import FUNCTION_WORDS, Tokenizer, load_tokenizer, noun_lexicon, verb_lexicon, words
from langbench.templates import load_library
from langbench.world import Catalogue, load_catalogue

TOP = 20
UNKNOWN_TYPE = "?"  # a family neither the manifest nor the template library knows (e.g. an imported release)


def top(counter: Counter[str], n: int = TOP) -> list[tuple[str, int]]:
    """The n most frequent entries, ties broken alphabetically so the output never depends on reading order."""
    return sorted(counter.items(), key=lambda item: (-item[1], item[0]))[:n]
BATCH = 512  # instructions tokenized together (a tokenizers file encodes a batch in parallel)


def histogram_summary(histogram: Counter[int], prefix: str) -> dict[str, float]:
    """Mean, median, p95 (nearest rank) and max of a histogram of integer values."""
    total = sum(histogram.values())
    if not total:
        return {f"{prefix}_mean": 0.0, f"{prefix}_median": 0.0, f"{prefix}_p95": 0.0, f"{prefix}_max": 0.0}
    values = sorted(histogram)

    def rank(k: int) -> int:  # the k-th smallest value, 1-based
        seen = 0
        for value in values:
            seen += histogram[value]
            if seen >= k:
                return value
        return values[-1]

    middle = (rank((total + 1) // 2) + rank(total // 2 + 1)) / 2
    return {
        f"{prefix}_mean": round(sum(v * n for v, n in histogram.items()) / total, 3),
        f"{prefix}_median": middle,
        f"{prefix}_p95": float(rank(-(-95 * total // 100))),
        f"{prefix}_max": float(values[-1]),
    }


@dataclass
class SplitCounter:
    """Everything stats reports about one split, accumulated one episode at a time."""

    split: str
    episodes: int = 0
    instruction_hashes: set[int] = field(default_factory=set)
    word_lengths: Counter[int] = field(default_factory=Counter)
    token_lengths: Counter[int] = field(default_factory=Counter)
    word_counts: Counter[str] = field(default_factory=Counter)
    plan_lengths: Counter[int] = field(default_factory=Counter)
    families: Counter[str] = field(default_factory=Counter)
    family_types: dict[str, str] = field(default_factory=dict)  # family -> task type (manifest, else the template library)
    object_counts: Counter[int] = field(default_factory=Counter)
    objects_on: Counter[str] = field(default_factory=Counter)
    named_receptacles: Counter[str] = field(default_factory=Counter)
    instances: Counter[int] = field(default_factory=Counter)  # "all the X" episodes by how many X their goal covers

    def add_batch(self, batch: list[EpisodeFacts], tokenizer: Tokenizer, receptacles: frozenset[str]) -> None:
        for facts, tokens in zip(batch, tokenizer.count([facts.instruction for facts in batch])):
            self.episodes += 1
            self.instruction_hashes.add(hash(facts.instruction))
            found = words(facts.instruction)
            self.word_lengths[len(found)] += 1
            self.word_counts.update(found)
            self.token_lengths[tokens] += 1
            self.plan_lengths[facts.plan_length] += 1
            self.families[facts.family] += 1
            self.object_counts[len(facts.object_receptacles)] += 1
            self.objects_on.update(facts.object_receptacles)
            if facts.goal_instances is not None:
                self.instances[facts.goal_instances] += 1
            for value in facts.binding_values:
                if value in receptacles:
                    self.named_receptacles[value] += 1

    def nouns(self, catalogue: Catalogue) -> Counter[str]:
        lexicon = noun_lexicon(catalogue)
        return Counter({word: n for word, n in self.word_counts.items() if word in lexicon})

    def verbs(self) -> Counter[str]:
        lexicon = verb_lexicon()
        return Counter({word: n for word, n in self.word_counts.items() if word in lexicon})

    def content_words(self) -> Counter[str]:
        return Counter({word: n for word, n in self.word_counts.items() if word not in FUNCTION_WORDS})

    def _shares(self, counts: Counter[str]) -> dict[str, float]:
        """Share of the split's episodes per key, largest first (ties alphabetical)."""
        return {key: round(n / self.episodes, 4) for key, n in top(counts, len(counts))} if self.episodes else {}

    def type_counts(self) -> Counter[str]:
        counts: Counter[str] = Counter()
        for family, n in self.families.items():
            counts[self.family_types.get(family, UNKNOWN_TYPE)] += n
        return counts

    def to_json(self, catalogue: Catalogue, tokenizer: Tokenizer) -> dict[str, Any]:
        return {
            "episodes": self.episodes,
            "unique_instructions": len(self.instruction_hashes),
            **histogram_summary(self.word_lengths, "words"),
            **histogram_summary(self.token_lengths, "tokens"),
            "tokenizer": tokenizer.name,
            "vocabulary_size": len(self.word_counts),
            "top_words": top(self.content_words()),
            "top_nouns": top(self.nouns(catalogue)),
            "top_verbs": top(self.verbs()),
            "plan_length_histogram": {str(k): self.plan_lengths[k] for k in sorted(self.plan_lengths)},
            **histogram_summary(self.plan_lengths, "plan"),
            "type_shares": self._shares(self.type_counts()),
            "family_shares": self._shares(self.families),
            **histogram_summary(self.object_counts, "objects"),
            **({"instance_shares": {str(k): round(n / sum(self.instances.values()), 4) for k, n in sorted(self.instances.items())}}
               if self.instances else {}),
            "receptacle_usage": {
                "objects_resting": dict(sorted(self.objects_on.items())),
                "named_in_instructions": dict(sorted(self.named_receptacles.items())),
            },
        }


@dataclass
class DatasetStats:
    """Per split counters of a dataset directory, plus what they were computed with."""

    splits: dict[str, SplitCounter]
    catalogue: Catalogue
    tokenizer: Tokenizer

    def to_json(self) -> dict[str, Any]:
        return {"splits": {name: counter.to_json(self.catalogue, self.tokenizer) for name, counter in self.splits.items()}}


def _batches(facts: Iterable[EpisodeFacts]) -> Iterator[list[EpisodeFacts]]:
    batch: list[EpisodeFacts] = []
    for item in facts:
        batch.append(item)
        if len(batch) == BATCH:
            yield batch
            batch = []
    if batch:
        yield batch


def dataset_stats(directory: Path, tokenizer_file: Path | None = None, catalogue: Catalogue | None = None,
                  validated: bool = False, verify: bool = True) -> DatasetStats:
    """Stream every shard of a split directory, of every split under a dataset root, or of an export (Parquet).

    `validated=True` parses each line into the pydantic Episode (slower; the benchmark's baseline).
    `verify` checks each shard's sha256 and episode count against the manifest first. A root holding a split
    directory with shards and no manifest is refused (validate fails it too): its split would be left out.
    """
    catalogue = catalogue or load_catalogue()
    tokenizer = load_tokenizer(tokenizer_file)
    reader: Callable[[Path, ShardInfo | None], Iterator[EpisodeFacts]] = validated_facts if validated else fast_facts
    receptacles = frozenset(catalogue.receptacles)
    counters: dict[str, SplitCounter] = {}
    library_types = {template.family: template.type for template in load_library()}
    splits = dataset_splits(directory)
    unlisted = unlisted_split_directories(directory)
    if unlisted:  # a split left out would change the totals in silence
        raise ShardError(f"holds shards but no {MANIFEST} (an interrupted generate? rerun it to finish): stats counts every split or none",
                         unlisted[0])
    for split, path in splits.items():
        manifest = split_manifest(path)
        family_types = {**library_types, **(manifest.mix.family_types if manifest.mix else {})}
        counter = counters[split] = SplitCounter(split, family_types=family_types)
        for shard, expected in split_shards(path, verify):
            facts = map(episode_facts, read_episodes(shard, expected)) if shard.suffix == PARQUET_SUFFIX else reader(shard, expected)
            for batch in _batches(facts):
                counter.add_batch(batch, tokenizer, receptacles)
    return DatasetStats(counters, catalogue, tokenizer)
