"""A scene as the domain sees it: the entities of one episode, and what its start must hold."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class SceneSymbols:
    """The entities of one episode: what each object is and what kind each receptacle is."""

    object_category: Mapping[str, str]  # object id -> category
    containers: frozenset[str]  # receptacles that open and hold objects inside
    receptacles: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class ObjectRequest:
    """Instances of `category` the scene must hold, on or in `receptacle` (None: anywhere).

    Grounding asks for them (a template's starts); scene placement fulfils them.
    """

    category: str
    receptacle: str | None
    count: int = 1
