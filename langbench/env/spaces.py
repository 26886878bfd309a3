"""The Text space of language observations, made safe for Gymnasium's async vector env with shared memory.

Gymnasium (1.4) reads a Text observation out of shared memory once, when the AsyncVectorEnv is built,
as a tuple of strings; arrays come back as views that later writes update, strings do not. Every
instruction then arrives as the blank text the memory held at the start. `LanguageText` reads its
shared memory as `LiveTexts`, a sequence that decodes the current bytes whenever it is read, so
`gymnasium.make_vec(..., vectorization_mode="async")` delivers the real instructions
(tests/env/test_wrappers.py runs it).
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any, overload

import numpy as np
from gymnasium import spaces
from gymnasium.vector.utils.shared_memory import read_from_shared_memory


class LanguageText(spaces.Text):
    """A Text space whose shared-memory copy is read live (see the module docstring)."""


class LiveTexts:
    """The strings of `n` environments as they stand in shared memory now; a deep copy is a plain tuple."""

    def __init__(self, space: LanguageText, memory: Any, n: int) -> None:
        self.space, self.memory, self.n = space, memory, n

    def _row(self, index: int) -> str:
        codes = np.frombuffer(self.memory.get_obj(), dtype=np.int32).reshape(self.n, self.space.max_length)[index]
        characters, limit = self.space.character_list, len(self.space.character_set)
        return "".join(characters[code] for code in codes if code < limit)

    def __len__(self) -> int:
        return self.n

    @overload
    def __getitem__(self, index: int) -> str: ...

    @overload
    def __getitem__(self, index: slice) -> tuple[str, ...]: ...

    def __getitem__(self, index: int | slice) -> str | tuple[str, ...]:
        if isinstance(index, slice):
            return tuple(self._row(i) for i in range(*index.indices(self.n)))
        if not -self.n <= index < self.n:
            raise IndexError(index)
        return self._row(index % self.n)

    def __iter__(self) -> Iterator[str]:
        return (self._row(i) for i in range(self.n))

    def __eq__(self, other: object) -> bool:
        return tuple(self) == (tuple(other) if isinstance(other, (tuple, list, LiveTexts)) else other)

    def __hash__(self) -> int:
        return hash(tuple(self))

    def __repr__(self) -> str:
        return repr(tuple(self))

    def __deepcopy__(self, memo: dict[int, Any]) -> tuple[str, ...]:
        return tuple(self)


@read_from_shared_memory.register(LanguageText)
def _read_live(space: LanguageText, shared_memory: Any, n: int = 1) -> LiveTexts:
    return LiveTexts(space, shared_memory, n)
