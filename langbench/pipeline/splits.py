"""Split definitions are data: data/splits.yaml says which templates, houses and categories a split uses."""

from __future__ import annotations

import enum
from pathlib import Path

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from langbench.errors import LangbenchError
from langbench.resources import data_file


class CategorySet(str, enum.Enum):
    TRAINING = "training"
    HELDOUT = "heldout"
    ALL = "all"


class InstructionPolicy(str, enum.Enum):
    """How a split draws instruction strings from its families' instruction space."""

    ANY = "any"  # independent draws; repeats allowed
    DISTINCT = "distinct"  # every episode a different string, by construction
    DISJOINT_FROM_TRAIN = "disjoint_from_train"  # distinct, and never a string the train split draws


class SplitSpec(BaseModel):
    """One dataset: template datasets it draws from, its house set, its object categories, its default size."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str
    datasets: tuple[str, ...] = Field(min_length=1)
    houses: str = "train"
    categories: CategorySet = CategorySet.TRAINING
    episodes: int = Field(default=100, gt=0)
    clutter: tuple[int, int] = (25, 35)
    instructions: InstructionPolicy = InstructionPolicy.ANY


def load_splits(path: Path | None = None) -> dict[str, SplitSpec]:
    path = path or data_file("splits.yaml")
    """Read split definitions (the packaged file by default); errors name the file and the field."""
    try:
        raw = yaml.safe_load(path.read_text(encoding="utf-8"))
        entries = dict(raw["splits"])
    except FileNotFoundError:
        raise LangbenchError("split definitions not found", path) from None
    except (yaml.YAMLError, KeyError, TypeError, ValueError, AttributeError) as exc:
        raise LangbenchError(f"expected a mapping with a 'splits' section ({type(exc).__name__})", path) from None
    splits = {}
    for name, value in entries.items():
        try:
            splits[name] = SplitSpec(name=name, **(value or {}))
        except TypeError:
            raise LangbenchError(f"splits.{name}: expected a mapping of fields", path) from None
        except ValidationError as exc:
            error = exc.errors()[0]
            raise LangbenchError(f"splits.{name}.{'.'.join(map(str, error['loc']))}: {error['msg']}", path) from None
    return splits

