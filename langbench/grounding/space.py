"""The instruction space: every distinct sentence the train families can produce, listed by construction.

A sentence is fixed by its phrasing and the entities of its shown placeholders (hidden sources
change the episode, not the words). Per family the valid shown bindings are a product of
candidate lists filtered by the `distinct` pairs, kept only when the hidden placeholders can
still be filled. Across phrasings, two entries give the same string exactly when their
phrasings have the same literal text around the same slot forms and the slots get the same
entities (entity nouns and their forms are all different words, see tests); those repeats are
dropped, first one kept, so every index of a `LibrarySpace` is a different sentence.
"""

from __future__ import annotations

import itertools
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from langbench.episodes.splits import SplitSpec
from langbench.errors import TemplateError
from langbench.grounding.bind import candidates, partners
from langbench.grounding.surface import sentence_case
from langbench.templates.schema import FIELD, FORMS, TRAIN_DATASET, Refer, Template
from langbench.world import Catalogue

_FORM_INDEX = {None: 0, **{form: i + 1 for i, form in enumerate(FORMS)}}


@dataclass(frozen=True)
class FamilySpace(Sequence[tuple[int, dict[str, str]]]):
    """One family's distinct (phrasing index, shown binding) pairs, indexable without listing them."""

    template: Template
    entities: tuple[str, ...]  # global entity list the rows index into
    rows: np.ndarray  # valid shown bindings: (bindings, len(template.shown)) entity indices
    kept: tuple[np.ndarray, ...]  # per phrasing, the row indices whose sentence is new
    offsets: np.ndarray  # cumulative count before each phrasing

    def __len__(self) -> int:
        return int(self.offsets[-1])

    def __getitem__(self, index: int) -> tuple[int, dict[str, str]]:  # type: ignore[override]
        if not -len(self) <= index < len(self):
            raise IndexError(index)
        index %= len(self)
        phrasing = int(np.searchsorted(self.offsets, index, side="right")) - 1
        row = self.rows[self.kept[phrasing][index - self.offsets[phrasing]]]
        return phrasing, {name: self.entities[int(e)] for name, e in zip(self.template.shown, row)}


@dataclass(frozen=True)
class LibrarySpace(Sequence[tuple[str, int, dict[str, str]]]):
    """Several families' spaces end to end: index -> (family, phrasing index, shown binding)."""

    families: tuple[FamilySpace, ...]

    @property
    def offsets(self) -> np.ndarray:
        return np.cumsum([0, *(len(f) for f in self.families)])

    def __len__(self) -> int:
        return int(self.offsets[-1])

    def __getitem__(self, index: int) -> tuple[str, int, dict[str, str]]:  # type: ignore[override]
        if not -len(self) <= index < len(self):
            raise IndexError(index)
        index %= len(self)
        offsets = self.offsets
        family = int(np.searchsorted(offsets, index, side="right")) - 1
        phrasing, binding = self.families[family][index - int(offsets[family])]
        return self.families[family].template.family, phrasing, binding


def valid_bindings(
    template: Template, catalogue: Catalogue, categories: tuple[str, ...], receptacles: tuple[str, ...], entities: dict[str, int]
) -> np.ndarray:
    """Every binding of the shown placeholders that satisfies the constraints and leaves the hidden ones fillable."""
    pools = {
        name: [entities[e] for e in candidates(template, name, catalogue, categories) if e in receptacles or e not in catalogue.receptacles]
        for name in template.placeholders
    }
    shown, hidden = template.shown, [n for n in template.placeholders if n not in template.shown]
    if any(not pools[name] for name in template.placeholders):
        return np.zeros((0, len(shown)), dtype=np.int16)
    grids = np.meshgrid(*(np.asarray(pools[name], dtype=np.int16) for name in shown), indexing="ij")
    rows = np.stack([grid.ravel() for grid in grids], axis=1) if shown else np.zeros((1, 0), dtype=np.int16)
    column = {name: i for i, name in enumerate(shown)}
    ok = np.ones(len(rows), dtype=bool)
    for a, b in template.distinct:
        if a in column and b in column:
            ok &= rows[:, column[a]] != rows[:, column[b]]
    rows = rows[ok]
    fillable = np.zeros(len(rows), dtype=bool)
    for values in itertools.product(*(pools[name] for name in hidden)):
        chosen = dict(zip(hidden, values))
        if any(chosen[h] == chosen[o] for h in hidden for o in partners(template, h) if o in chosen):
            continue
        mask = np.ones(len(rows), dtype=bool)
        for h, value in chosen.items():
            for other in partners(template, h):
                if other in column:
                    mask &= rows[:, column[other]] != value
        fillable |= mask
    return rows[fillable]


def pattern_key(phrasing: str) -> str:
    """The phrasing's fixed text with each slot replaced by its form, normalised as realise() does."""
    return sentence_case(FIELD.sub(lambda m: f"\x00{m.group(2) or ''}\x00", phrasing))


def library_space(
    templates: Sequence[Template], catalogue: Catalogue, categories: tuple[str, ...], receptacles: tuple[str, ...] | None = None
) -> LibrarySpace:
    """The distinct sentences of `templates` over `categories` and `receptacles` (all of the catalogue's by default)."""
    receptacles = receptacles if receptacles is not None else tuple(catalogue.receptacles)
    names = (*catalogue.categories, *catalogue.receptacles)
    entities = {name: i for i, name in enumerate(names)}
    keys = [[pattern_key(phrasing) for phrasing in template.phrasings] for template in templates]
    shared = {key for key, n in Counter(key for row in keys for key in row).items() if n > 1}
    seen: dict[str, list[np.ndarray]] = {}  # only patterns that occur more than once need comparing
    families = []
    for template, template_keys in zip(templates, keys):
        for name in template.shown:
            if template.placeholders[name].refer is not Refer.NAME:
                raise TemplateError(f"family {template.family}: placeholder {name!r} is not named by its noun", "instruction space")
        rows = valid_bindings(template, catalogue, categories, receptacles, entities)
        column = {name: i for i, name in enumerate(template.shown)}
        kept = []
        everything = np.arange(len(rows), dtype=np.int32)
        for index, key in enumerate(template_keys):
            if key not in shared:
                kept.append(everything)
                continue
            slots = template.slots(index)
            surface = np.stack(
                [rows[:, column[name]].astype(np.int64) * len(_FORM_INDEX) + _FORM_INDEX[form] for name, form in slots], axis=1
            ) if slots else np.zeros((len(rows), 0), dtype=np.int64)
            earlier = seen.setdefault(key, [])
            fresh = ~_rows_in(surface, np.concatenate(earlier)) if earlier else np.ones(len(rows), dtype=bool)
            kept.append(np.flatnonzero(fresh).astype(np.int32))
            earlier.append(surface[fresh])
        offsets = np.cumsum([0, *(len(k) for k in kept)])
        families.append(FamilySpace(template, names, rows, tuple(kept), offsets))
    return LibrarySpace(tuple(families))


def _rows_in(rows: np.ndarray, table: np.ndarray) -> np.ndarray:
    """For each row of `rows`, whether it occurs in `table` (same width)."""
    if len(table) == 0 or len(rows) == 0:
        return np.zeros(len(rows), dtype=bool)
    width = rows.shape[1]
    view = np.dtype((np.void, 8 * width))
    return np.isin(np.ascontiguousarray(rows).view(view).ravel(), np.ascontiguousarray(table).view(view).ravel())


def instruction_space(template: Template, catalogue: Catalogue, categories: tuple[str, ...]) -> FamilySpace:
    """One family's distinct (phrasing index, binding of the shown placeholders), in a fixed order."""
    return library_space([template], catalogue, categories).families[0]


def library_counts(
    templates: Sequence[Template], catalogue: Catalogue, splits: Mapping[str, SplitSpec] | None = None
) -> dict[str, object]:
    """Families and phrasings in all and per split, and the exact number of distinct train sentences.

    Per split (data/splits.yaml) only the families it gives episodes count: those of the template
    datasets it draws on (New Scenes reuses train's) whose task type its mix weighs above 0. Without
    `splits` every dataset counts as its own split.
    """
    def tally(members: list[Template]) -> dict[str, int]:
        return {"families": len(members), "phrasings": sum(len(t.phrasings) for t in members)}

    if splits is None:
        by_split = {dataset: tally([t for t in templates if t.dataset == dataset]) for dataset in sorted({t.dataset for t in templates})}
    else:
        by_split = {split: tally([t for t in templates if spec.gives_episodes(t.dataset, t.type)]) for split, spec in sorted(splits.items())}
    train = [template for template in templates if template.dataset == TRAIN_DATASET]
    return {
        "families": len(templates),
        "phrasings": sum(len(template.phrasings) for template in templates),
        "by_split": by_split,
        "distinct_train_instructions": len(library_space(train, catalogue, catalogue.training_categories)),
    }
