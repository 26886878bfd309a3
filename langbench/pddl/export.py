"""Write the domain and one problem per episode as standard PDDL files that other planners read.

`domain.pddl` is the shared STRIPS domain. An episode whose goal is a conjunction of facts gets
`<episode_id>.pddl` against it; any other goal is compiled (see pddl/model.py) and its problem
comes with its own `<episode_id>.domain.pddl`, the shared domain plus the compilation.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from unified_planning.io import PDDLWriter
from unified_planning.model import Problem

from langbench.episodes import Episode, read_manifest, read_shard
from langbench.episodes.shards import atomic_write
from langbench.episodes.symbolic import episode_goal, episode_symbols, initial_facts, type_members
from langbench.errors import LangbenchError
from langbench.logic import ground_quantifiers
from langbench.pddl.model import GOAL_REACHED, DomainModel
from langbench.planning.task import GoalTooLarge, to_dnf
from langbench.world import Catalogue

DOMAIN_FILE = "domain.pddl"
DOMAIN_NAME = "langbench"


@dataclass(frozen=True, slots=True)
class ExportedProblem:
    """Where one episode's files went; a compiled goal costs its plans one extra reach_goal step."""

    episode_id: str
    domain: Path
    problem: Path
    compiled: bool


def episode_problem(model: DomainModel, episode: Episode, catalogue: Catalogue) -> Problem:
    """The unified-planning problem of one episode, its goal grounded over the entities present."""
    members = type_members(episode, catalogue)
    try:
        clauses = to_dnf(ground_quantifiers(episode_goal(episode), members))
    except GoalTooLarge as exc:
        raise LangbenchError(f"goal too large to compile: {exc}", episode.episode_id) from None
    kinds = {r.name: r.kind for r in episode.receptacles}
    return model.problem(episode.episode_id, episode_symbols(episode).object_category, kinds, initial_facts(episode), clauses)


def is_compiled(problem: Problem) -> bool:
    return any(fluent.name == GOAL_REACHED for fluent in problem.fluents)


def domain_text(model: DomainModel) -> str:
    """The shared domain: every type of the catalogue, the seven skills, no goal compilation."""
    return PDDLWriter(model.problem(DOMAIN_NAME, {}, {}, frozenset(), [frozenset()])).get_domain()


def problem_texts(problem: Problem) -> tuple[str | None, str]:
    """(own domain text or None for the shared domain, problem text)."""
    writer = PDDLWriter(problem)
    text = writer.get_problem()
    if is_compiled(problem):
        return writer.get_domain(), text
    own = text.split("\n", 2)[1]  # " (:domain NAME-domain)"
    return None, text.replace(own, f" (:domain {DOMAIN_NAME}-domain)", 1)


def dataset_episodes(directory: Path) -> Iterator[Episode]:
    manifest = read_manifest(directory)
    for shard in manifest.shards:
        yield from read_shard(directory / shard.file)


def export_dataset(directory: Path, out: Path, catalogue: Catalogue, limit: int | None = None) -> list[ExportedProblem]:
    """Write domain.pddl and every episode's problem (at most `limit`) of a dataset directory into `out`."""
    out.mkdir(parents=True, exist_ok=True)
    model = DomainModel(catalogue)
    shared = out / DOMAIN_FILE
    atomic_write(shared, domain_text(model).encode())
    exported = []
    for episode in dataset_episodes(directory):
        if limit is not None and len(exported) >= limit:
            break
        own, text = problem_texts(episode_problem(model, episode, catalogue))
        problem_path = out / f"{episode.episode_id}.pddl"
        domain_path = shared
        if own is not None:
            domain_path = out / f"{episode.episode_id}.domain.pddl"
            atomic_write(domain_path, own.encode())
        atomic_write(problem_path, text.encode())
        exported.append(ExportedProblem(episode.episode_id, domain_path, problem_path, own is not None))
    return exported
