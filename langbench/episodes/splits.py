"""Split definitions are data: data/splits.yaml says which templates, houses and categories a split uses."""

from __future__ import annotations

import enum
import functools
from pathlib import Path

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from langbench.episodes.names import SPLIT_NAME
from langbench.errors import LangbenchError
from langbench.resources import data_file


class CategorySet(str, enum.Enum):
    TRAINING = "training"
    HELDOUT = "heldout"
    ALL = "all"


class SplitRole(str, enum.Enum):
    """What a split is for: training an agent, or measuring one."""

    TRAIN = "train"
    EVALUATION = "evaluation"


class Aggregate(str, enum.Enum):
    """The paper's two groups of evaluation splits (Table 5); Total is the mean over both."""

    PARAPHRASTIC_ROBUSTNESS = "paraphrastic_robustness"
    BEHAVIOR_GENERALIZATION = "behavior_generalization"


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
    # Salts the digests that choose each family's held-back sentences (pipeline/held_back.py); the
    # file's top-level `held_back_salt`, the packaged file's when a file has none.
    held_back_salt: str = Field(default_factory=lambda: packaged_salt(), min_length=1)
    # How a split is reported, not how it is made: left out of the settings a run records, so
    # they never bind a directory or change a shard.
    role: SplitRole = Field(default=SplitRole.EVALUATION, exclude=True)
    aggregate: Aggregate | None = Field(default=None, exclude=True)

    @model_validator(mode="after")
    def _train_counts_in_no_aggregate(self) -> "SplitSpec":
        if self.role is SplitRole.TRAIN and self.aggregate is not None:
            raise ValueError("a train split counts in no aggregate")
        return self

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

    def unmixed(self, task_type: str) -> bool:
        """Whether the split has a mix that does not list `task_type` (a type listed at 0 is left out on purpose)."""
        return self.weights is not None and task_type not in self.weights

    def gives_episodes(self, dataset: str, task_type: str) -> bool:
        """Whether a family of this template dataset and task type gets episodes in the split: drawn on, and weighed above 0."""
        weights = self.weights
        return dataset in self.datasets and (weights is None or weights.get(task_type, 0.0) > 0)

    @field_validator("clutter")
    @classmethod
    def _clutter_range(cls, value: tuple[int, int]) -> tuple[int, int]:
        return check_clutter_range(value)


ALL_SPLITS = "all"  # generate --split all


def check_clutter_range(value: tuple[int, int]) -> tuple[int, int]:
    """A clutter range is [low, high] with 0 <= low <= high."""
    low, high = value
    if low < 0 or high < low:
        raise ValueError(f"expected [low, high] with 0 <= low <= high, got [{low}, {high}]")
    return value


def check_split_name(name: object, where: Path | str) -> str:
    """The one rule for a split's name, wherever it is given (a splits file, --split of import-llarp).

    Split names become directory names under --out, so they must be identifiers (no '/', '..', spaces);
    `all` stands for every split on the command line, so no split may be named so.
    """
    field = "splits: split name" if isinstance(where, Path) else "split name"
    if not isinstance(name, str) or not SPLIT_NAME.fullmatch(name):
        raise LangbenchError(f"{field} {name!r} is not an identifier (letters, digits and _ only)", where)
    if name == ALL_SPLITS:
        raise LangbenchError(f"{field} {name!r} is reserved: --split {ALL_SPLITS} means every split of the file", where)
    return name


def check_clutter_fits(spec: SplitSpec, capacity: int) -> None:
    """Refuse clutter beyond what the split's houses can hold (more would silently be left out)."""
    if spec.clutter[1] > capacity:
        raise LangbenchError(f"splits.{spec.name}.clutter: at most {capacity} objects fit in a house of set "
                             f"{spec.houses!r}, got {list(spec.clutter)}")


def _yaml_where(path: Path, exc: yaml.YAMLError) -> str:
    """file:line of a YAML syntax error (its problem mark), or just the file."""
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    return f"{path}:{mark.line + 1}" if mark is not None else str(path)


def _read_yaml(path: Path) -> object:
    try:
        return yaml.safe_load(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise LangbenchError("split definitions not found", path) from None
    except yaml.YAMLError as exc:
        problem = getattr(exc, "problem", None) or type(exc).__name__
        raise LangbenchError(f"not valid YAML: {problem}", _yaml_where(path, exc)) from None


@functools.cache
def packaged_salt() -> str:
    """The packaged data/splits.yaml's `held_back_salt`: the same held-back sentences for every seed."""
    path = data_file("splits.yaml")
    raw = _read_yaml(path)
    salt = raw.get("held_back_salt") if isinstance(raw, dict) else None
    if not isinstance(salt, str) or not salt:
        raise LangbenchError("held_back_salt: expected a non-empty string", path)
    return salt


def load_splits(path: Path | None = None) -> dict[str, SplitSpec]:
    """Read split definitions (the packaged file by default); errors name the file and the field."""
    path = path or data_file("splits.yaml")
    raw = _read_yaml(path)
    try:
        entries = dict(raw["splits"])  # type: ignore[index]
        salt = raw.get("held_back_salt", None)  # type: ignore[union-attr]
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise LangbenchError(f"expected a mapping with a 'splits' section ({type(exc).__name__})", path) from None
    if salt is not None and (not isinstance(salt, str) or not salt):
        raise LangbenchError("held_back_salt: expected a non-empty string", path)
    splits = {}
    for name, value in entries.items():
        check_split_name(name, path)
        try:
            fields = {**(value or {})}
            if "held_back_salt" in fields:
                raise LangbenchError(f"splits.{name}.held_back_salt: set it once, at the top of the file (train and new scenes must share it)", path)
            if salt is not None:
                fields["held_back_salt"] = salt
            splits[name] = SplitSpec(name=name, **fields)
        except TypeError:
            raise LangbenchError(f"splits.{name}: expected a mapping of fields", path) from None
        except ValidationError as exc:
            error = exc.errors()[0]
            raise LangbenchError(f"{'.'.join(['splits', name, *map(str, error['loc'])])}: {error['msg']}", path) from None
    return splits


@functools.cache
def packaged_splits() -> dict[str, SplitSpec]:
    """The packaged data/splits.yaml, read once: what evaluate, stats and validate know of split roles and order."""
    return load_splits()


def train_splits() -> tuple[str, ...]:
    """The packaged splits whose role is train, in file order."""
    return tuple(name for name, spec in packaged_splits().items() if spec.role is SplitRole.TRAIN)


def split_order() -> tuple[str, ...]:
    """Every packaged split in the order reports list them: the file's order."""
    return tuple(packaged_splits())


def aggregate_members() -> dict[Aggregate, tuple[str, ...]]:
    """Each aggregate with the packaged splits that count in it, in file order."""
    splits = packaged_splits()
    return {aggregate: tuple(name for name, spec in splits.items() if spec.aggregate is aggregate) for aggregate in Aggregate}
