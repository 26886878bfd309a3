"""The defects of an imported release itself, kept apart from langbench's own checks so a user can audit it.

An episode imported from the official LLaRP release carries `release_plan`. Its structural
checks (schema, checksums, plan replay, entities) are langbench's and must pass; what the
release did wrong is reported here under its own check names, with every episode id:
- release_goal_false_at_start: the goal must not already hold where the episode starts (the
  import then stores the one skill that keeps it true, so the environment can score it).
- release_plan_reaches_goal: the release's plan, replayed as its robot does it (llarp_plan),
  must be possible and end with the goal true.
- release_heldout_not_train_target: no held-out category is the target of a train episode.
- release_train_instructions_distinct: no train instruction appears twice.
- release_eval_instructions_unseen / release_eval_houses_unseen: no evaluation episode uses a
  train instruction or a train house (the paper: "All non-train datasets are on unseen scenes").
"""

from __future__ import annotations

from langbench.episodes import Episode
from langbench.episodes.symbolic import episode_goal, episode_symbols, initial_facts, type_members
from langbench.importers.llarp_plan import optimal_plan, release_replay
from langbench.logic import evaluate
from langbench.planning.solve import replay
from langbench.validate.checks import EPISODE_CHECKS, EpisodeCheck, check_plan
from langbench.validate.hygiene import TrainMemory
from langbench.validate.report import ValidationReport
from langbench.world import Catalogue

RELEASE = "release_"  # the prefix of every release check: the same names as langbench's own hygiene checks
START, PLAN = "goal_false_at_start", "plan_reaches_goal"


def is_imported(episode: Episode) -> bool:
    return episode.release_plan is not None


def _goal_true_at_start(episode: Episode, catalogue: Catalogue) -> bool:
    return evaluate(episode_goal(episode), initial_facts(episode), type_members(episode, catalogue))


def check_imported_plan(episode: Episode, catalogue: Catalogue) -> str | None:
    """plan_replay for an import: as for generated episodes, except that a goal true at the start is the release's defect."""
    if not _goal_true_at_start(episode, catalogue):
        return check_plan(episode, catalogue)
    states = replay(tuple(episode.plan), initial_facts(episode), episode_symbols(episode))
    if states is None or len(states) < 2:
        return "plan contains an invalid skill" if states is None else "empty plan: the environment scores success after a skill"
    return None if evaluate(episode_goal(episode), states[-1], type_members(episode, catalogue)) else "goal false after the plan"


def check_imported_optimal(episode: Episode, catalogue: Catalogue) -> str | None:
    """optimal_plan for an import: no shorter plan than the stored one, the way the importer plans (llarp_plan)."""
    result = optimal_plan(episode_goal(episode), initial_facts(episode), episode_symbols(episode), type_members(episode, catalogue))
    if not result.skills:
        return f"replanning gives {result.verdict.value}, stored plan has {len(episode.plan)} steps"
    if len(result.skills) != len(episode.plan):
        return f"stored plan has {len(episode.plan)} steps, the optimal plan {len(result.skills)}"
    return None


IMPORT_CHECKS: dict[str, EpisodeCheck] = {**EPISODE_CHECKS, "plan_replay": check_imported_plan}


class ReleaseAudit:
    """Feed every imported episode, train split first; each check's failures land in report.release_defects."""

    def __init__(self, catalogue: Catalogue, report: ValidationReport) -> None:
        self.catalogue = catalogue
        self.memory = TrainMemory(catalogue, report.defect, RELEASE)

    def observe(self, episode: Episode, train: bool) -> None:
        self.memory.record(START, episode, lambda: self._start_problem(episode))
        self.memory.record(PLAN, episode, lambda: self._plan_problem(episode))
        if train:
            self.memory.train(episode, distinct=True)
        else:
            self.memory.evaluation(episode)

    def _start_problem(self, episode: Episode) -> str | None:
        return "goal already true at the start" if _goal_true_at_start(episode, self.catalogue) else None

    def _plan_problem(self, episode: Episode) -> str | None:
        replayed = release_replay(episode.release_plan or [], initial_facts(episode), episode_symbols(episode))
        if replayed.problem is not None:
            return replayed.problem
        if not evaluate(episode_goal(episode), replayed.final, type_members(episode, self.catalogue)):
            return "goal false after the release's plan"
        return None
