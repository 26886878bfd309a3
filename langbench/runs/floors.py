"""A split's floor: the best score of the probes that ignore the skill the split tests, on the same episodes.

A score at or under the floor says nothing of that skill: an agent that ignores it reaches as much
(issue 34). Which probes ignore which split's skill is `SKILL_PROBES` (runs/probes.py has the
probes); a split not listed there, e.g. one of a user's splits file, gets the probes that ignore the
object words and the whole instruction. `langbench report` computes the floors over the very
episodes its runs played, in the variants they were played in; bench/fidelity.py prints them per split.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from langbench.runs.agents import AgentFactory
from langbench.runs.loop import play_split
from langbench.runs.player import AgentPlayer
from langbench.runs.probes import (
    DirectionBlindProbe, DirectionBlindRightProbe, DoorProbe, FirstBranchProbe, OneEachProbe, SecondBranchProbe, SweepProbe,
)
from langbench.episodes import Episode
from langbench.world import Catalogue

PROBES: dict[str, tuple[str, AgentFactory]] = {  # name -> (what it ignores, the probe)
    "sweep": ("the object words", SweepProbe),
    "blind_left": ("the direction (prefers left)", DirectionBlindProbe),
    "blind_right": ("the direction (prefers right)", DirectionBlindRightProbe),
    "first_branch": ("the condition (first branch)", FirstBranchProbe),
    "second_branch": ("the condition (second branch)", SecondBranchProbe),
    "one_each": ('"all" (one of each)', OneEachProbe),
    "doors": ("the whole instruction (flips every door)", DoorProbe),
}
DEFAULT_PROBES = ("sweep", "doors")
SKILL_PROBES: dict[str, tuple[str, ...]] = {
    "spatial_relationships": ("blind_left", "blind_right"),
    "conditional_instructions": ("first_branch", "second_branch"),
    "multiple_objects": ("one_each",),
    "referring_expressions": ("sweep",),
    "context": ("sweep",),
    "novel_objects": ("sweep",),
    "irrelevant_text": ("sweep",),
    "multiple_rearrangements": ("sweep", "doors"),
    "rephrasing": ("doors",),
    "new_scenes": ("doors",),
    "train": ("doors",),
}


@dataclass(frozen=True)
class Floor:
    """The best probe on one split: its success rate, and every probe's."""

    split: str
    harder: bool
    scores: dict[str, float]

    @property
    def success_rate(self) -> float:
        return max(self.scores.values())

    @property
    def probe(self) -> str:
        """The name of the best probe (the first of equals in `SKILL_PROBES` order)."""
        return max(self.scores, key=lambda name: self.scores[name])

    def to_json(self) -> dict[str, object]:
        return {"success_rate": round(self.success_rate, 4), "probe": self.probe, "ignores": PROBES[self.probe][0],
                "harder": self.harder, "probes": {name: round(score, 4) for name, score in self.scores.items()}}


def probes_for(split: str) -> tuple[str, ...]:
    return SKILL_PROBES.get(split, DEFAULT_PROBES)


def split_floor(split: str, episodes: Sequence[Episode], harder: bool = False, seed: int = 0,
                catalogue: Catalogue | None = None) -> Floor:
    """Each of the split's probes once over `episodes`, in order, seeded as evaluate seeds an agent."""
    return Floor(split, harder, {name: play_split(split, episodes, AgentPlayer(PROBES[name][1], name, seed), harder, catalogue).success_rate
                                 for name in probes_for(split)})
