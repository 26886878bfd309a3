"""Load data/catalogue.yaml into typed, validated objects and answer type-hierarchy questions."""

from __future__ import annotations

import enum
from functools import cached_property
from pathlib import Path

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from langbench.errors import CatalogueError
from langbench.resources import data_file
from langbench.world.words import indefinite, plural

PICKABLE = "pickable_object"
RECEPTACLE = "receptacle"


class ReceptacleKind(str, enum.Enum):
    """Surfaces hold objects on top; containers hold them inside and open and close."""

    SURFACE = "surface"
    CONTAINER = "container"


class Category(BaseModel):
    """A pickable object category such as 'apple'; `name` is its PDDL type and id prefix."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    name: str
    group: str
    size: tuple[float, float, float]
    shape: str = Field(pattern="^(box|sphere|cylinder)$")
    colour: str
    form: str
    material: str
    uses: tuple[str, ...]
    shares_uses_with: tuple[str, ...] = ()  # categories that could serve the same situations (kept out of a context scene)
    heldout: bool = False
    upright: bool = False  # an open vessel: it rests only upright (scenes/rest.py)
    display: str = ""
    article: str | None = Field(default=None, pattern="^(a|an)$")
    plural: str | None = None

    @property
    def noun(self) -> str:
        return self.display or self.name.replace("_", " ")

    @property
    def with_article(self) -> str:
        return indefinite(self.noun, self.article)

    @property
    def plural_noun(self) -> str:
        return plural(self.noun, self.plural)


class Receptacle(BaseModel):
    """A piece of furniture objects rest on or in; `name` is its PDDL object name."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    name: str
    kind: ReceptacleKind
    size: tuple[float, float, float]
    capacity: int = Field(gt=0)
    display: str
    default_open: bool = False

    @property
    def opens(self) -> bool:
        return self.kind is ReceptacleKind.CONTAINER

    @property
    def noun(self) -> str:
        return self.display


class Catalogue(BaseModel):
    """Every category and receptacle of the world, and the type hierarchy above them."""

    model_config = ConfigDict(frozen=True)

    groups: dict[str, str]
    categories: dict[str, Category]
    receptacles: dict[str, Receptacle]

    @cached_property
    def supertypes(self) -> dict[str, tuple[str, ...]]:
        """Each type name mapped to itself and its ancestors, nearest first."""
        chain: dict[str, tuple[str, ...]] = {PICKABLE: (PICKABLE,), RECEPTACLE: (RECEPTACLE,)}
        for group in self.groups:
            chain[group] = (group, PICKABLE)
        for kind in ReceptacleKind:
            chain[kind.value] = (kind.value, RECEPTACLE)
        for category in self.categories.values():
            chain[category.name] = (category.name, *chain[category.group])
        return chain

    def is_a(self, type_name: str, ancestor: str) -> bool:
        return ancestor in self.supertypes.get(type_name, ())

    def receptacle_type(self, receptacle: str) -> str:
        return self.receptacles[receptacle].kind.value

    @cached_property
    def training_categories(self) -> tuple[str, ...]:
        return tuple(name for name, c in self.categories.items() if not c.heldout)

    @cached_property
    def heldout_categories(self) -> tuple[str, ...]:
        return tuple(name for name, c in self.categories.items() if c.heldout)

    def categories_of(self, type_name: str) -> tuple[str, ...]:
        """The categories that are `type_name` or below it (a group, pickable_object or a category)."""
        return tuple(name for name in self.categories if self.is_a(name, type_name))

    def noun(self, entity_type: str) -> str:
        """The English noun of a category, group or receptacle name."""
        if entity_type in self.categories:
            return self.categories[entity_type].noun
        if entity_type in self.receptacles:
            return self.receptacles[entity_type].noun
        return entity_type.replace("_", " ")


def _snake(name: str) -> str:
    return name.strip().replace(" ", "_")


def load_catalogue(path: Path | None = None) -> Catalogue:
    """Read and validate a catalogue file; the packaged one by default."""
    path = path or data_file("catalogue.yaml")
    try:
        raw = yaml.safe_load(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise CatalogueError("catalogue file not found", path) from None
    except yaml.YAMLError as exc:
        raise CatalogueError(f"not valid YAML: {exc}".splitlines()[0], path) from None
    try:
        groups = dict(raw["groups"])
        sections = (("categories", raw["categories"]), ("receptacles", raw["receptacles"]))
    except (KeyError, TypeError) as exc:
        raise CatalogueError(f"missing or malformed section {exc}", path) from None
    entries: dict[str, dict] = {"categories": {}, "receptacles": {}}
    for section, items in sections:
        model = Category if section == "categories" else Receptacle
        for key, value in (items or {}).items():
            name = _snake(key) if section == "categories" else key
            try:
                entries[section][name] = model(name=name, **value)
            except TypeError:
                raise CatalogueError(f"{section}.{key}: expected a mapping of fields", path) from None
            except ValidationError as exc:
                error = exc.errors()[0]
                field = ".".join(str(part) for part in error["loc"])
                raise CatalogueError(f"{section}.{key}.{field}: {error['msg']}", path) from None
    categories, receptacles = entries["categories"], entries["receptacles"]
    for category in categories.values():
        if category.group not in groups:
            raise CatalogueError(f"category {category.name!r} names unknown group {category.group!r}", path)
        unknown = [other for other in category.shares_uses_with if _snake(other) not in categories]
        if unknown:
            raise CatalogueError(f"categories.{category.name}.shares_uses_with: unknown category {unknown[0]!r}", path)
    return Catalogue(groups=groups, categories=categories, receptacles=receptacles)
