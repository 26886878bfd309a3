"""English surface forms of catalogue nouns: the indefinite article by sound, and plurals."""

from __future__ import annotations

_VOWEL_LETTERS = frozenset("aeiou")


def indefinite(noun: str, override: str | None = None) -> str:
    """'an apple', 'a lemon'; `override` ('a' or 'an') wins where spelling misleads ('an hour')."""
    article = override or ("an" if noun[:1].lower() in _VOWEL_LETTERS else "a")
    return f"{article} {noun}"


def plural(noun: str, override: str | None = None) -> str:
    """'apples', 'boxes', 'strawberries'; irregular forms come from the catalogue's `plural`."""
    if override:
        return override
    head, _, last = noun.rpartition(" ")
    prefix = f"{head} " if head else ""
    if last.endswith(("s", "x", "z", "ch", "sh")):
        return f"{prefix}{last}es"
    if last.endswith("y") and last[-2:-1] not in _VOWEL_LETTERS:
        return f"{prefix}{last[:-1]}ies"
    return f"{prefix}{last}s"
