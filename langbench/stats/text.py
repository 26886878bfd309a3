"""Words, tokens, nouns and verbs of instructions, with no downloaded models or corpora.

Words are lower-cased runs of letters and digits (an apostrophe may join: "rubik's").
The default tokenizer splits on whitespace and makes each punctuation mark a token of its own;
`load_tokenizer` wraps a tokenizers-library JSON file instead.
Parts of speech come from lexicons, not a tagger: nouns are the words of the catalogue's
category, group and receptacle nouns (plurals included) plus a short list of household
nouns; verbs are the words of the verb lexicon below, with their regular inflections.
A word can be both (a "place", a "drop"): it is counted in both tables; a lexicon cannot tell
the object "can" from "can you", so both count as the noun.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from functools import lru_cache
from pathlib import Path
from typing import Protocol

from langbench.errors import LangbenchError
from langbench.world import Catalogue

WORD = re.compile(r"[a-z0-9]+(?:'[a-z]+)?")
DEFAULT_TOKEN = re.compile(r"\w+|[^\w\s]")
DEFAULT_TOKENIZER = "whitespace+punctuation"

# Function words left out of the "most frequent words" table (they still count in the vocabulary).
FUNCTION_WORDS = frozenset(
    "a an the and or but if then else of to in on onto into at by for from with off out over up down it its "
    "is are be this that these those there here me my you your i we our please can could would will".split()
)

# Base forms of the verbs instructions use to ask for rearrangement, search and containers.
VERB_BASES = (
    "arrange bring carry clean clear close collect deliver deposit detach displace drop empty exchange fetch "
    "find get give go grab hand head interchange lay leave locate look make move navigate need open pick place "
    "position put rearrange relocate remove retrieve return seek set shift shut store swap switch take "
    "tidy trade transfer transport walk want"
).split()
# "left" and "stand" are left out: in this domain they name receptacles ("left counter", "TV stand").
IRREGULAR_VERBS = "brought got gave gone went grabbed laid made put set shut took taken swapped dropped".split()
HOUSEHOLD_NOUNS = "room house kitchen counter table floor fridge refrigerator drawer shelf door location".split()


def words(text: str) -> list[str]:
    return WORD.findall(text.lower())


def _inflections(base: str) -> set[str]:
    stem = base[:-1] if base.endswith("e") else base
    third = base + "es" if base.endswith(("s", "x", "ch", "sh")) else base + "s"
    return {base, third, stem + "ing", stem + "ed" if base.endswith("e") else base + "ed"}


@lru_cache(maxsize=1)
def verb_lexicon() -> frozenset[str]:
    return frozenset(word for base in VERB_BASES for word in _inflections(base)) | frozenset(IRREGULAR_VERBS)


def noun_lexicon(catalogue: Catalogue) -> frozenset[str]:
    """Every word of a category noun (singular and plural), group name or receptacle noun, plus household nouns."""
    found = set(HOUSEHOLD_NOUNS) | set(catalogue.groups)
    for category in catalogue.categories.values():
        found.update(words(category.noun))
        found.update(words(category.plural_noun))
    colours = {category.colour for category in catalogue.categories.values()}
    for receptacle in catalogue.receptacles.values():
        found.update(word for word in words(receptacle.noun) if word not in colours and word not in ("left", "right"))
    return frozenset(found - FUNCTION_WORDS)  # "pair of scissors" makes no noun of "of"


class Tokenizer(Protocol):
    name: str

    def count(self, texts: Sequence[str]) -> list[int]:
        """Tokens in each text."""


class PunctuationTokenizer:
    """Whitespace-separated words, each punctuation mark its own token."""

    name = DEFAULT_TOKENIZER

    def count(self, texts: Sequence[str]) -> list[int]:
        return [len(DEFAULT_TOKEN.findall(text)) for text in texts]


class FileTokenizer:
    """A tokenizers-library tokenizer loaded from its JSON file; special tokens are not counted."""

    def __init__(self, path: Path) -> None:
        from tokenizers import Tokenizer as HFTokenizer

        try:
            self._tokenizer = HFTokenizer.from_file(str(path))
        except Exception as exc:  # the Rust side raises a bare Exception for a missing or malformed file
            raise LangbenchError(f"not a tokenizers JSON file ({str(exc).splitlines()[0][:120]})", path) from None
        self.name = path.name

    def count(self, texts: Sequence[str]) -> list[int]:
        return [len(encoding.ids) for encoding in self._tokenizer.encode_batch(list(texts), add_special_tokens=False)]


def load_tokenizer(path: Path | None) -> Tokenizer:
    return PunctuationTokenizer() if path is None else FileTokenizer(path)
