"""Split definitions are data: data/splits.yaml says which templates, houses and categories a split uses."""

from __future__ import annotations

import enum
from pathlib import Path

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from langbench.errors import LangbenchError
from langbench.resources import data_file


class CategorySet(str, enum.Enum):
    TRAINING = "training"
    HELDOUT = "heldout"
    ALL = "all"


class InstructionPolicy(str, enum.Enum):
    """How a split draws instruction strings from its families' instruction space."""

    ANY = "any"  # independent draws; repeats allowed
    SPREAD = "spread"  # a family's sentences all used before any repeats, repeats spread evenly
    DISTINCT = "distinct"  # every episode a different string, by construction (the mix bends to capacity)
    DISJOINT_FROM_TRAIN = "disjoint_from_train"  # spread over sentences the train split never draws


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
    # (task type, weight) pairs, written as a mapping; a type's families share its weight equally.
    # None: every family alike. A tuple, not a dict, so that a spec stays hashable.
    mix: tuple[tuple[str, float], ...] | None = None

    @field_validator("mix", mode="before")
    @classmethod
    def _pairs(cls, mix: object) -> object:
        return tuple(mix.items()) if isinstance(mix, dict) else mix

    @field_validator("mix")
    @classmethod
    def _weights(cls, mix: tuple[tuple[str, float], ...] | None) -> tuple[tuple[str, float], ...] | None:
        if mix is not None and (not mix or any(w < 0 for _, w in mix) or not sum(w for _, w in mix) > 0):
            raise ValueError("mix needs task types with weights >= 0, not all 0")
        return mix

    @property
    def weights(self) -> dict[str, float] | None:
        """The mix as task type -> weight, or None when every family weighs the same."""
        return dict(self.mix) if self.mix is not None else None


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

