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


class SplitSpec(BaseModel):
    """One dataset: template datasets it draws from, its house set, its object categories, its default size."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str
    datasets: tuple[str, ...] = Field(min_length=1)
    houses: str = "train"
    categories: CategorySet = CategorySet.TRAINING
    episodes: int = Field(default=100, gt=0)
    clutter: tuple[int, int] = (25, 35)


def load_splits(path: Path | None = None) -> dict[str, SplitSpec]:
    path = path or data_file("splits.yaml")
    try:
        raw = yaml.safe_load(path.read_text(encoding="utf-8"))
        entries = raw["splits"]
        return {name: SplitSpec(name=name, **value) for name, value in entries.items()}
    except FileNotFoundError:
        raise LangbenchError("split definitions not found", path) from None
    except (yaml.YAMLError, KeyError, TypeError, AttributeError) as exc:
        raise LangbenchError(f"malformed split definitions ({type(exc).__name__})", path) from None
    except ValidationError as exc:
        error = exc.errors()[0]
        raise LangbenchError(f"{'.'.join(map(str, error['loc']))}: {error['msg']}", path) from None
