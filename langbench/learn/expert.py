"""DAgger's expert: the optimal next skill from the environment's current state, by the planner itself.

Not the stored plan: after the learner's own mistakes the stored plan no longer applies, so the expert
runs the same optimal search that proved the episode solvable (planning.solve) from the facts that
hold now. Reading the true state is privileged; only a trainer builds one.
"""

from __future__ import annotations

from langbench.env.env import LanguageRearrangementEnv
from langbench.episodes.symbolic import type_members
from langbench.errors import LangbenchError
from langbench.planning.solve import Verdict, solve


class PlannerExpert:
    """Plans from the env's current state; the env must be built with privileged=True."""

    def __init__(self, env: LanguageRearrangementEnv) -> None:
        if not env.privileged:
            raise LangbenchError("the planner expert reads the true state: build the env with privileged=True")
        self.env = env
        self._members: tuple[str, dict[str, tuple[str, ...]]] | None = None

    def plan(self) -> tuple[str, ...] | None:
        """An optimal skill sequence from now to the goal; () when it holds, None when it is out of reach within the skill table's budget."""
        compiled, facts = self.env.compiled, self.env.facts()
        episode = compiled.episode
        if self._members is None or self._members[0] != episode.episode_id:
            self._members = (episode.episode_id, type_members(episode, self.env.catalogue))
        result = solve(compiled.goal, facts, compiled.symbols, self._members[1], self.env.domain.budget)
        if result.verdict is Verdict.ALREADY_TRUE:
            return ()
        return result.skills if result.verdict is Verdict.SOLVED else None

    def next_skill(self) -> str | None:
        """The first skill of an optimal plan from now (None when there is none)."""
        plan = self.plan()
        return plan[0] if plan else None
