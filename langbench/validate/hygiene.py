"""Split hygiene across a dataset root: what the train split holds constrains the evaluation splits."""

from __future__ import annotations

from langbench.episodes import Episode
from langbench.episodes.symbolic import episode_goal, type_members
from langbench.errors import LangbenchError
from langbench.logic.expr import atoms
from langbench.validate.checks import quantifier_types
from langbench.validate.report import ValidationReport
from langbench.world import Catalogue

HELDOUT = "heldout_not_train_target"
TRAIN_DISTINCT = "train_instructions_distinct"
HOUSES_UNSEEN = "eval_houses_unseen"
INSTRUCTIONS_UNSEEN = "eval_instructions_unseen"


def heldout_targets(episode: Episode, catalogue: Catalogue) -> set[str]:
    """Held-out categories the episode's goal is about: bound by the instruction, quantified over, or named."""
    heldout = set(catalogue.heldout_categories)
    category_of = {obj.id: obj.category for obj in episode.objects}
    found = {value for value in episode.binding.values() if value in heldout}
    goal = episode_goal(episode)
    members = type_members(episode, catalogue)
    for type_name in quantifier_types(goal):
        if type_name in heldout:
            found.add(type_name)
        found.update(category_of[e] for e in members.get(type_name, ()) if category_of.get(e) in heldout)
    for atom in atoms(goal):
        found.update(category_of[term] for term in atom.args if category_of.get(term) in heldout)
    return found


class SplitHygiene:
    """Feed the train split first, then the evaluation splits; each episode adds to the hygiene tallies.

    Memory holds the train split's instruction strings and house ids (150,000 strings for the full split).
    """

    def __init__(self, catalogue: Catalogue, report: ValidationReport) -> None:
        self.catalogue = catalogue
        self.report = report
        self.train_instructions: set[str] = set()
        self.train_houses: set[str] = set()
        self.saw_train = False

    def observe_train(self, episode: Episode) -> None:
        self.saw_train = True
        try:
            targets = heldout_targets(episode, self.catalogue)
            problem = f"held-out target {', '.join(sorted(targets))}" if targets else None
        except (LangbenchError, KeyError) as exc:
            problem = f"cannot check: {type(exc).__name__}: {exc}"
        self.report.tally(HELDOUT).record(problem is None, f"{episode.episode_id}: {problem}")
        repeated = episode.instruction in self.train_instructions
        self.report.tally(TRAIN_DISTINCT).record(not repeated, f"{episode.episode_id}: repeats {episode.instruction!r}")
        self.train_instructions.add(episode.instruction)
        self.train_houses.add(episode.house_id)

    def observe_eval(self, episode: Episode) -> None:
        """An evaluation episode's house and instruction must both be unseen in train."""
        if not self.saw_train:
            return
        seen_house = episode.house_id in self.train_houses
        self.report.tally(HOUSES_UNSEEN).record(not seen_house, f"{episode.episode_id}: house {episode.house_id} is a train house")
        seen = episode.instruction in self.train_instructions
        self.report.tally(INSTRUCTIONS_UNSEEN).record(not seen, f"{episode.episode_id}: train instruction {episode.instruction!r}")
