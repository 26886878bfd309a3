"""Make episodes: template -> grounding -> proposed scene (draft), then settled scene -> planning (finish).

Physics sits between the two stages so a shard can settle many drafts at once; any stage may
reject the candidate.
"""

from __future__ import annotations

import hashlib
import zlib
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from langbench.domain import fact_text
from langbench.episodes import Episode, ObjectState, ReceptacleState
from langbench.episodes.symbolic import episode_symbols, goal_instances, initial_facts, type_members
from langbench.errors import LangbenchError, Rejection
from langbench.grounding import GroundedTask, GroundingContext, ground_template
from langbench.grounding.space import LibrarySpace, library_space
from langbench.logic import to_json, to_pddl
from langbench.pipeline.held_back import held_back
from langbench.pipeline.schedule import InstructionSchedule, family_weights
from langbench.episodes.splits import CategorySet, InstructionPolicy, SplitSpec, check_clutter_fits
from langbench.planning.solve import Verdict, solve
from langbench.resources import data_file
from langbench.scenes import House, PlacedScene, house_set, receptacle_neighbours
from langbench.scenes.physics import PhysicsWorld
from langbench.scenes.placement import Proposal, propose
from langbench.templates import Template, TemplateLibrary, load_library
from langbench.world import Catalogue, load_catalogue


@dataclass
class World:
    """Everything episode making reads: loaded once per process, never mutated."""

    catalogue: Catalogue
    library: TemplateLibrary
    catalogue_digest: str

    @classmethod
    def load(cls) -> "World":
        path = data_file("catalogue.yaml")
        return cls(load_catalogue(path), load_library(), hashlib.sha256(path.read_bytes()).hexdigest())

    @cached_property
    def _physics(self) -> dict[str | None, PhysicsWorld]:
        return {}

    def physics(self, mesh_dir: str | None = None) -> PhysicsWorld:
        """The process's physics world for primitive shapes, or for the real meshes in `mesh_dir`."""
        if mesh_dir not in self._physics:
            self._physics[mesh_dir] = PhysicsWorld(Path(mesh_dir) if mesh_dir else None)
        return self._physics[mesh_dir]


@dataclass(frozen=True)
class SplitPlan:
    """A split resolved against the world and a seed: its templates, houses, categories, instruction order."""

    spec: SplitSpec
    seed: int
    templates: tuple[Template, ...]
    houses: tuple[House, ...]
    categories: tuple[str, ...]
    catalogue: Catalogue

    @classmethod
    def resolve(cls, spec: SplitSpec, world: World, seed: int = 0) -> "SplitPlan":
        templates = tuple(t for dataset in spec.datasets for t in world.library.for_dataset(dataset))
        if not templates:
            raise LangbenchError(f"split {spec.name!r}: no template family has dataset in {list(spec.datasets)}")
        try:
            houses = tuple(house_set(spec.houses, world.catalogue))
        except KeyError:
            raise LangbenchError(f"split {spec.name!r}: unknown house set {spec.houses!r}") from None
        catalogue = world.catalogue
        check_clutter_fits(spec, min(sum(catalogue.receptacles[name].capacity for name in house.receptacles) for house in houses))
        categories = {
            CategorySet.TRAINING: catalogue.training_categories,
            CategorySet.HELDOUT: catalogue.heldout_categories,
            CategorySet.ALL: tuple(catalogue.categories),
        }[spec.categories]
        return cls(spec, seed, templates, houses, categories, catalogue)

    @cached_property
    def space(self) -> LibrarySpace:
        """Every distinct instruction string the split's families can produce, per family, in a fixed order."""
        return library_space(self.templates, self.catalogue, self.categories)

    @cached_property
    def held_back(self) -> tuple[np.ndarray, ...]:
        """Per family, the indices of its sentences held back from train (by their words, the same for every seed)."""
        return tuple(held_back(space, self.catalogue, self.spec.held_back_salt) for space in self.space.families)

    def schedule(self, total: int) -> InstructionSchedule:
        """The family of each episode by the split's mix, and its sentence unless the split draws sentences freely."""
        policy = self.spec.instructions
        pool = zlib.crc32(("|".join(sorted(self.spec.datasets)) + "|" + self.spec.categories.value).encode())
        try:
            weights = family_weights(self.templates, self.spec.weights)
        except LangbenchError as exc:
            raise LangbenchError(f"split {self.spec.name!r}: {exc}") from None
        if policy is InstructionPolicy.ANY:
            return InstructionSchedule(self.templates, tuple(weights), policy, self.seed, pool, total)
        return InstructionSchedule(self.templates, tuple(weights), policy, self.seed, pool, total, self.space.families, self.held_back)


@dataclass(frozen=True)
class Draft:
    """An episode candidate up to its proposed scene: grounded, objects placed, not yet settled or planned."""

    house: House
    task: GroundedTask
    proposals: tuple[Proposal, ...]


def draft_episode(
    plan: SplitPlan,
    world: World,
    rng: np.random.Generator,
    choice: tuple[Template, int | None, dict[str, str] | None],
    mesh_dir: str | None = None,
) -> Draft:
    """Ground an instruction and propose where its objects and the clutter go, or Rejection (no room).

    `choice` fixes the template and, unless they are None (splits drawing sentences freely), the
    phrasing and shown entities; everything else is drawn from `rng`. `mesh_dir` holds real
    meshes that replace the primitive object shapes. This is all the episode draws from `rng`.
    """
    catalogue = world.catalogue
    house = plan.houses[int(rng.integers(len(plan.houses)))]
    context = GroundingContext(receptacles=tuple(house.receptacles), neighbours=receptacle_neighbours(house))
    template, phrasing_index, binding = choice
    fixed = None if phrasing_index is None or binding is None else (phrasing_index, binding)
    task = ground_template(template, catalogue, rng, plan.categories, context, choice=fixed)
    clutter_pool = [c for c in catalogue.training_categories if c not in task.avoid_in_clutter]
    low, high = plan.spec.clutter
    proposals = propose(house, catalogue, task.requests, clutter_pool, int(rng.integers(low, high + 1)), rng,
                        world.physics(mesh_dir).shapes(catalogue))
    return Draft(house, task, tuple(proposals))


def finish_episode(plan: SplitPlan, world: World, draft: Draft, scene: PlacedScene, episode_id: str, seed: list[int]) -> Episode:
    """The episode of a draft whose scene settled: planner-validated, or Rejection with the planner's verdict."""
    catalogue = world.catalogue
    house, task = draft.house, draft.task
    episode = Episode(
        episode_id=episode_id,
        split=plan.spec.name,
        family=task.family,
        phrasing_index=task.phrasing_index,
        instruction=task.instruction,
        binding=dict(task.binding),
        goal=to_json(task.goal),
        goal_pddl=to_pddl(task.goal),
        house_id=house.house_id,
        receptacles=[
            ReceptacleState(
                name=name, kind=catalogue.receptacles[name].kind.value, position=(p.x, p.y, 0.0),
                yaw=round(p.yaw, 6), size=p.size, opened=name in task.opened or catalogue.receptacles[name].default_open,
            )
            for name, p in house.receptacles.items()
        ],
        objects=[
            ObjectState(id=o.object_id, category=o.category, receptacle=o.receptacle, position=o.position, orientation=o.orientation)
            for o in scene.objects
        ],
        plan=[],
        subgoals=[],
        seed=seed,
    )
    members = type_members(episode, catalogue)
    episode.goal_instances = goal_instances(task.goal, members)
    result = solve(task.goal, initial_facts(episode), episode_symbols(episode), members)
    if result.verdict is not Verdict.SOLVED:
        raise Rejection(result.verdict.rejection)
    episode.plan = list(result.skills)
    episode.subgoals = [[fact_text(fact) for fact in step] for step in result.subgoals]
    return episode
