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

from langbench.episodes import Episode
from langbench.episodes.symbolic import episode_goal, episode_symbols, initial_facts, type_members
from langbench.errors import LangbenchError
from langbench.files import output_directory
from langbench.episodes.reader import dataset_splits, read_episodes, split_shards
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


def dataset_episodes(directory: Path, verify: bool = True) -> Iterator[Episode]:
    """The episodes of one split directory (or exported split), each file checked against its manifest unless `verify` is False."""
    for path, expected in split_shards(directory, verify):
        yield from read_episodes(path, expected)


def _export_split(directory: Path, staging: Path, model: DomainModel, catalogue: Catalogue, limit: int | None,
                  verify: bool) -> list[ExportedProblem]:
    """Write one split's domain and problems into `staging` (paths recorded as they will be after the move)."""
    staging.mkdir(parents=True, exist_ok=True)
    (staging / DOMAIN_FILE).write_text(domain_text(model))
    exported = []
    for episode in dataset_episodes(directory, verify):
        if limit is not None and len(exported) >= limit:
            break
        own, text = problem_texts(episode_problem(model, episode, catalogue))
        domain_name = DOMAIN_FILE
        if own is not None:
            domain_name = f"{episode.episode_id}.domain.pddl"
            (staging / domain_name).write_text(own)
        (staging / f"{episode.episode_id}.pddl").write_text(text)
        exported.append(ExportedProblem(episode.episode_id, Path(domain_name), Path(f"{episode.episode_id}.pddl"), own is not None))
    return exported


def export_dataset(directory: Path, out: Path, catalogue: Catalogue, limit: int | None = None,
                   verify: bool = True) -> list[ExportedProblem]:
    """Write domain.pddl and every episode's problem (at most `limit` per split) into `out`.

    A split directory exports into `out`; a dataset root (or an export) into `out/<split>` for each split. Every
    file is built aside first and moved into place only when all of them were written
    (`files.output_directory`), so a failing export (bad shard, unwritable or full disk) leaves
    nothing; a rerun replaces the problems of the earlier export, stale ones included, and keeps
    any other file.
    """
    splits = dataset_splits(directory)
    single = list(splits.values()) == [directory]  # DIRECTORY is itself one split
    model = DomainModel(catalogue)
    exported: list[ExportedProblem] = []
    with output_directory(out, "export-pddl") as staging:
        for split, split_dir in splits.items():
            target = out if single else out / split
            written = _export_split(split_dir, staging if single else staging / split, model, catalogue, limit, verify)
            exported.extend(ExportedProblem(item.episode_id, target / item.domain, target / item.problem, item.compiled)
                            for item in written)
    return exported
