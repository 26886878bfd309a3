"""Re-solve a stored episode and say whether its plan is still optimal (for `langbench validate --replan`)."""

from __future__ import annotations

from langbench.episodes import Episode
from langbench.episodes.symbolic import episode_goal, episode_symbols, initial_facts, type_members
from langbench.planning.solve import Verdict, solve
from langbench.world import Catalogue


def replan_check(episode: Episode, catalogue: Catalogue) -> str | None:
    """None when a fresh optimal search finds a plan exactly as long as the stored one; else what differs."""
    result = solve(episode_goal(episode), initial_facts(episode), episode_symbols(episode), type_members(episode, catalogue))
    if result.verdict is not Verdict.SOLVED:
        return f"replanning gives {result.verdict.value}, stored plan has {len(episode.plan)} steps"
    if len(result.skills) != len(episode.plan):
        return f"stored plan has {len(episode.plan)} steps, the optimal plan {len(result.skills)}"
    return None
