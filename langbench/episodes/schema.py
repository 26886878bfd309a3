"""The episode and manifest formats: what any agent or tool reads, published as JSON Schema."""

from __future__ import annotations

import string
from typing import Any

from pydantic import BaseModel, ConfigDict, Field

from langbench.episodes.names import EPISODE_ID_PATTERN, SPLIT_NAME_PATTERN

SCHEMA_VERSION = 1


IMPORTED_DIGEST_PREFIX = "llarp-release:"  # template_digest of a split converted from the official release (no seeds)
# What an instruction may be, the one rule validate checks and the env's Text observation holds.
INSTRUCTION_MAX_LENGTH = 1024
INSTRUCTION_CHARSET = frozenset(string.ascii_letters + string.digits + string.punctuation + " ")


def instruction_problem(text: str) -> str | None:
    """None when `text` is an instruction the env can observe (1..1024 printable ASCII characters); else what is wrong."""
    if not text.strip():
        return "instruction is empty"
    if len(text) > INSTRUCTION_MAX_LENGTH:
        return f"instruction has {len(text):,} characters, more than {INSTRUCTION_MAX_LENGTH:,}"
    outside = sorted(set(text) - INSTRUCTION_CHARSET)
    if outside:
        return f"instruction holds {outside[0]!r}: only printable ASCII letters, digits, punctuation and spaces"
    return None


class ObjectState(BaseModel):
    """One object: its category, the receptacle it rests on or in, its settled pose."""

    model_config = ConfigDict(extra="forbid")

    id: str
    category: str
    receptacle: str
    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float] = Field(description="quaternion x, y, z, w")


class ReceptacleState(BaseModel):
    """One receptacle of the house: where it stands, which way it faces, whether it is open."""

    model_config = ConfigDict(extra="forbid")

    name: str
    kind: str = Field(description="surface or container")
    position: tuple[float, float, float]
    yaw: float
    size: tuple[float, float, float]
    opened: bool = False


class Episode(BaseModel):
    """A grounded instruction in a populated house, with the optimal plan that solves it."""

    model_config = ConfigDict(extra="forbid")

    schema_version: int = SCHEMA_VERSION
    episode_id: str = Field(pattern=EPISODE_ID_PATTERN, description="<split>-NNNNN-SSSSS (llarp-<split>-NNNNN when imported); a path part of what evaluate and report write")
    split: str = Field(pattern=SPLIT_NAME_PATTERN)
    family: str
    phrasing_index: int
    instruction: str
    binding: dict[str, str] = Field(description="placeholder -> category or receptacle")
    goal: dict[str, Any] = Field(description="goal tree: atom / and / or / not / exists / forall")
    goal_pddl: str
    house_id: str
    receptacles: list[ReceptacleState]
    objects: list[ObjectState]
    plan: list[str] = Field(description="optimal skill sequence, e.g. nav(sink), pick(apple)")
    subgoals: list[list[str]] = Field(description="per plan step, the facts it makes true")
    seed: list[int] = Field(description="SeedSequence entropy and spawn key this episode was drawn from")
    goal_instances: int | None = Field(
        default=None, exclude_if=lambda count: count is None, ge=0,
        description="goals over every instance of a type (\"all the apples\", multiple objects): how many objects the scene holds of it",
    )
    release_plan: list[str] | None = Field(
        default=None, exclude_if=lambda plan: plan is None,
        description="imported episodes only: the source release's own plan as skills, one per release step (not replayable as is)",
    )


class ShardInfo(BaseModel):
    model_config = ConfigDict(extra="forbid")

    file: str
    episodes: int
    sha256: str
    bytes: int


class SplitMix(BaseModel):
    """How a split's episodes are spread over task types and families: asked for, and scheduled."""

    model_config = ConfigDict(extra="forbid")

    instructions: str = Field(description="the split's instruction policy: any, spread, distinct or disjoint_from_train")
    declared: dict[str, float] = Field(description="task type -> share of episodes the split's mix asks for")
    family_types: dict[str, str] = Field(description="family -> its task type")
    scheduled: dict[str, int] = Field(description="family -> episodes it got (differs from declared when distinct sentences run out)")
    sentences: dict[str, int] | None = Field(default=None, description="family -> distinct sentences it offers this split (None: drawn freely)")


class Manifest(BaseModel):
    """What a dataset directory holds and how it was made."""

    model_config = ConfigDict(extra="forbid")

    schema_version: int = SCHEMA_VERSION
    langbench_version: str
    split: str
    seed: int
    episodes: int
    shard_size: int
    shards: list[ShardInfo]
    template_digest: str
    catalogue_digest: str
    meshes_digest: str | None = Field(default=None, description="sha256 of the real-mesh directory, if one replaced the primitives")
    action_space: list[str] = Field(default_factory=list, description="skill of each Discrete action index, the same in every episode")
    rejections: dict[str, int] = Field(default_factory=dict)
    mix: SplitMix | None = Field(default=None, description="task types and families of the split, asked for and scheduled")
    settling: dict[str, int] = Field(default_factory=dict, description="scene candidates accepted at rest without simulation, and simulated by why")
    timings: dict[str, float] = Field(default_factory=dict)
