"""Split hygiene across a dataset root: what the train split holds constrains the evaluation splits.

With `validate EVAL_ROOT --against TRAIN_ROOT` the evaluation splits are also checked against the train
split of another root (say one generated with another seed): no evaluation instruction or house may be
one that train holds (checks named `against_` + the same names).

Within a split, the instruction policy its manifest declares is checked: no episode repeats another's
(instruction, house, object layout); `distinct` splits never repeat a sentence; `spread` (and
`disjoint_from_train`) splits use every sentence a family offers before any repeats, evenly; and
each family holds the episodes the manifest says the mix gave it. A manifest without a mix record
(older datasets, imports) gets the old rule: train sentences distinct.
"""

from __future__ import annotations

import hashlib
from collections import Counter

from collections.abc import Callable

from langbench.episodes import Episode, Manifest
from langbench.episodes.symbolic import episode_goal, type_members
from langbench.errors import LangbenchError
from langbench.logic import And, Exists, Expr, ForAll, Not, Or
from langbench.logic.expr import atoms
from langbench.validate.checks import quantifier_types
from langbench.validate.report import CheckTally, DefectTally, ValidationReport
from langbench.world import Catalogue

HELDOUT = "heldout_not_train_target"
TRAIN_DISTINCT = "train_instructions_distinct"
DISTINCT = "instructions_distinct"
UNIQUE = "episodes_unique"
SPREAD = "instructions_spread"
MIX = "mix_as_scheduled"
TRAIN_NO_FOR_ALL = "train_no_for_all"
HOUSES_UNSEEN = "eval_houses_unseen"
INSTRUCTIONS_UNSEEN = "eval_instructions_unseen"
SENTENCE_POLICIES = ("spread", "disjoint_from_train")


def layout_key(episode: Episode) -> bytes:
    """A digest of what makes an episode: its instruction, house and every object's category, place and pose."""
    digest = hashlib.blake2b(digest_size=16)
    digest.update(f"{episode.instruction}\0{episode.house_id}\0".encode())
    for obj in sorted(episode.objects, key=lambda o: o.id):
        digest.update(f"{obj.category}|{obj.receptacle}|{obj.position}|{obj.orientation}\0".encode())
    return digest.digest()


def has_for_all(expr: Expr) -> bool:
    """Whether a goal quantifies over all instances anywhere (the concept train never shows)."""
    if isinstance(expr, ForAll):
        return True
    if isinstance(expr, (And, Or)):
        return any(has_for_all(child) for child in expr.children)
    if isinstance(expr, Not):
        return has_for_all(expr.child)
    return isinstance(expr, Exists) and has_for_all(expr.body)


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


class TrainMemory:
    """What the train split holds that evaluation must not reuse, and the checks that use it.

    Generated data records them as checks (`report.tally`), an imported release as its own defects
    (`report.defect`, names prefixed `release_`): one memory, two sinks.
    """

    def __init__(self, catalogue: Catalogue, sink: Callable[[str], CheckTally | DefectTally], prefix: str = "") -> None:
        self.catalogue, self.sink, self.prefix = catalogue, sink, prefix
        self.instructions: set[str] = set()
        self.houses: set[str] = set()
        self.seen = False
        self.complete = True  # False once a damaged shard kept train episodes unread

    def record(self, name: str, episode: Episode, check: Callable[[], str | None]) -> None:
        try:
            problem = check()
        except (LangbenchError, KeyError, ValueError) as exc:
            problem = f"cannot check: {type(exc).__name__}: {exc}"
        self.sink(self.prefix + name).record(problem is None, f"{episode.episode_id}: {problem}")

    def remember(self, episode: Episode) -> None:
        """Keep a train episode's instruction and house, unchecked (train under another root, `validate --against`)."""
        self.seen = True
        self.instructions.add(episode.instruction)
        self.houses.add(episode.house_id)

    def train(self, episode: Episode, distinct: bool) -> None:
        """No held-out target; with `distinct`, no instruction seen before in train."""
        self.record(HELDOUT, episode, lambda: _heldout_problem(episode, self.catalogue))
        if distinct:
            repeated = episode.instruction in self.instructions
            self.record(TRAIN_DISTINCT, episode, lambda: f"repeats {episode.instruction!r}" if repeated else None)
        self.remember(episode)

    def evaluation(self, episode: Episode) -> None:
        """An evaluation episode's house and instruction must both be unseen in train (once train was read)."""
        if not self.seen:
            return
        house = episode.house_id in self.houses
        self.record(HOUSES_UNSEEN, episode, lambda: f"house {episode.house_id} is a train house" if house else None)
        seen = episode.instruction in self.instructions
        self.record(INSTRUCTIONS_UNSEEN, episode, lambda: f"train instruction {episode.instruction!r}" if seen else None)


def _heldout_problem(episode: Episode, catalogue: Catalogue) -> str | None:
    targets = heldout_targets(episode, catalogue)
    return f"held-out target {', '.join(sorted(targets))}" if targets else None


class SplitHygiene:
    """Feed each split (train first) between `begin_split` and `end_split`; each episode adds to the tallies.

    Memory holds the train split's instruction strings and house ids (150,000 strings for the full split),
    and per split one 16-byte digest per episode and one count per (family, sentence).
    """

    def __init__(self, catalogue: Catalogue, report: ValidationReport, against: TrainMemory | None = None) -> None:
        self.report = report
        self.train = TrainMemory(catalogue, report.tally)
        self.against = against  # the train split of another dataset root, when validating against one
        self._split = ""
        self._train_split = False
        self._manifest: Manifest | None = None
        self._episodes: set[bytes] = set()
        self._sentences: Counter[tuple[str, str]] = Counter()
        self._families: Counter[str] = Counter()

    def begin_split(self, split: str, manifest: Manifest, train: bool = False) -> None:
        self._split, self._manifest, self._train_split = split, manifest, train
        self._episodes, self._sentences, self._families = set(), Counter(), Counter()

    def _observe(self, episode: Episode) -> None:
        """The checks of the split's own instruction policy, one episode at a time."""
        mix = self._manifest.mix if self._manifest is not None else None
        if mix is None:
            return
        key = layout_key(episode)
        self.report.tally(UNIQUE).record(key not in self._episodes, f"{episode.episode_id}: repeats an earlier episode's instruction, house and layout")
        self._episodes.add(key)
        if mix.instructions == "distinct":
            repeated = self._sentences[(episode.family, episode.instruction)] > 0
            self.report.tally(DISTINCT).record(not repeated, f"{episode.episode_id}: repeats {episode.instruction!r}")
        self._sentences[(episode.family, episode.instruction)] += 1
        self._families[episode.family] += 1

    def end_split(self, complete: bool = True) -> None:
        """Per family: as many episodes as scheduled, and (spread policies) every sentence before any repeats.

        Both need every episode of the split: when a damaged shard kept some unread (`complete` False),
        they are left out rather than failed, and a damaged train split leaves out what evaluation checks against it.
        """
        mix = self._manifest.mix if self._manifest is not None else None
        if not complete and self._train_split:
            self.train.complete = False
        if mix is None:
            return
        if not complete:
            self.report.leave_out(MIX, self._split)
            if mix.instructions in SENTENCE_POLICIES and mix.sentences is not None:
                self.report.leave_out(SPREAD, self._split)
            return
        for family in sorted(set(mix.scheduled) | set(self._families)):
            got, wanted = self._families[family], mix.scheduled.get(family, 0)
            self.report.tally(MIX).record(got == wanted, f"{self._split}/{family}: {got} episodes, the manifest's mix scheduled {wanted}")
        if mix.instructions not in SENTENCE_POLICIES or mix.sentences is None:
            return
        uses: dict[str, list[int]] = {}
        for (family, _), count in self._sentences.items():
            uses.setdefault(family, []).append(count)
        for family, counts in sorted(uses.items()):
            offered = mix.sentences.get(family, 0)
            even = max(counts) - min(counts) <= 1 and (max(counts) == 1 or len(counts) >= offered)
            self.report.tally(SPREAD).record(
                even, f"{self._split}/{family}: {len(counts)} of its {offered} sentences used {min(counts)}-{max(counts)} times each"
            )

    def observe_train(self, episode: Episode) -> None:
        self._observe(episode)
        self.train.train(episode, distinct=self._manifest is None or self._manifest.mix is None)
        self.train.record(TRAIN_NO_FOR_ALL, episode,
                          lambda: "the goal quantifies over all instances (forall)" if has_for_all(episode_goal(episode)) else None)

    def observe_eval(self, episode: Episode) -> None:
        """An evaluation episode's house and instruction must be unseen in train (left out when train was damaged) and in the other root's train."""
        self._observe(episode)
        if self.against is not None:
            self.against.evaluation(episode)
        if not self.train.complete:
            self.report.leave_out(HOUSES_UNSEEN, self._split)
            self.report.leave_out(INSTRUCTIONS_UNSEEN, self._split)
            return
        self.train.evaluation(episode)
