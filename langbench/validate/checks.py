"""Checks of one episode on its own: the stored plan replayed, every named entity present, the instance count."""

from __future__ import annotations

from collections.abc import Callable

from langbench.domain import DOMAIN
from langbench.episodes import Episode
from langbench.episodes.schema import instruction_problem
from langbench.episodes.symbolic import episode_goal, episode_symbols, goal_instances, initial_facts, type_members
from langbench.errors import GoalError
from langbench.logic import And, Exists, Expr, ForAll, Not, Or, evaluate
from langbench.logic.expr import atoms
from langbench.planning.solve import replay
from langbench.world import Catalogue


def check_plan(episode: Episode, catalogue: Catalogue) -> str | None:
    """None when the goal is false at the start and true after the stored plan; else what is wrong."""
    goal = episode_goal(episode)
    members = type_members(episode, catalogue)
    initial = initial_facts(episode)
    if evaluate(goal, initial, members):
        return "goal already true at the start"
    if len(episode.plan) > DOMAIN.budget:
        return f"plan has {len(episode.plan)} steps, more than the budget's {DOMAIN.budget}"
    states = replay(tuple(episode.plan), initial, episode_symbols(episode))
    if states is None:
        return "plan contains an invalid skill"
    if not evaluate(goal, states[-1], members):
        return "goal false after the plan"
    return None


def quantifier_types(expr: Expr) -> list[str]:
    """The types the goal's exists / forall range over, outermost first."""
    if isinstance(expr, (Exists, ForAll)):
        return [expr.type, *quantifier_types(expr.body)]
    if isinstance(expr, (And, Or)):
        return [name for child in expr.children for name in quantifier_types(child)]
    if isinstance(expr, Not):
        return quantifier_types(expr.child)
    return []


def check_entities(episode: Episode, catalogue: Catalogue) -> str | None:
    """Every category or receptacle the instruction names (its binding) and every goal constant exists in the scene.

    Binding values that are not catalogue names (free text a family may bind) are not entities
    and are left alone; quantifier types must be known types of the catalogue.
    """
    objects = {obj.id for obj in episode.objects}
    receptacles = {receptacle.name for receptacle in episode.receptacles}
    categories = {obj.category for obj in episode.objects}
    for placeholder, value in sorted(episode.binding.items()):
        if value in catalogue.receptacles and value not in receptacles:
            return f"{placeholder}={value}: receptacle not in the house"
        if (value in catalogue.categories or value in catalogue.groups) and not any(
            catalogue.is_a(category, value) for category in categories
        ):
            return f"{placeholder}={value}: no object of that type in the scene"
    try:
        goal = episode_goal(episode)
    except GoalError as exc:
        return f"goal: {exc}"
    for type_name in quantifier_types(goal):
        if type_name not in catalogue.supertypes:
            return f"goal quantifies over unknown type {type_name!r}"
    for atom in atoms(goal):
        for term in atom.args:
            if not term.startswith("?") and term not in objects and term not in receptacles:
                return f"goal names {term!r}, which is neither an object nor a receptacle of the scene"
    return None


def check_instances(episode: Episode, catalogue: Catalogue) -> str | None:
    """None when the recorded instance count of an "all the X" goal is what the scene holds (and absent elsewhere)."""
    expected = goal_instances(episode_goal(episode), type_members(episode, catalogue))
    if episode.goal_instances != expected:
        return f"goal_instances is {episode.goal_instances}, the scene holds {expected} instances the goal covers"
    return None


def check_optimal(episode: Episode, catalogue: Catalogue) -> str | None:
    """None when a fresh search finds no shorter plan than the stored one (validate.replan owns the search)."""
    from langbench.validate.replan import replan_check

    return replan_check(episode, catalogue)


EpisodeCheck = Callable[[Episode, Catalogue], "str | None"]
def check_instruction(episode: Episode, catalogue: Catalogue) -> str | None:
    """None when the instruction is one the env can observe: the rule evaluate applies (episodes.schema)."""
    return instruction_problem(episode.instruction)


EPISODE_CHECKS: dict[str, EpisodeCheck] = {"plan_replay": check_plan, "entities": check_entities, "instruction": check_instruction,
                                     "goal_instances": check_instances}
REPLAN_CHECK = "optimal_plan"
