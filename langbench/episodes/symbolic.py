"""The symbolic view of an episode that the planner, the validator and the env all share."""

from __future__ import annotations

from langbench.domain import HAND_EMPTY, START, SceneSymbols
from langbench.episodes.schema import Episode
from langbench.logic import Expr, Fact, ForAll, from_json
from langbench.world import Catalogue


def episode_symbols(episode: Episode) -> SceneSymbols:
    return SceneSymbols(
        object_category={obj.id: obj.category for obj in episode.objects},
        containers=frozenset(r.name for r in episode.receptacles if r.kind == "container"),
        receptacles=tuple(r.name for r in episode.receptacles),
    )


def initial_facts(episode: Episode) -> frozenset[Fact]:
    """The start state: robot at the start pose, hand empty, objects where they rest, containers open or closed."""
    containers = {r.name for r in episode.receptacles if r.kind == "container"}
    facts: set[Fact] = {("robot_at", START), HAND_EMPTY}
    for obj in episode.objects:
        facts.add(("inside" if obj.receptacle in containers else "on_top", obj.id, obj.receptacle))
    for receptacle in episode.receptacles:
        if receptacle.kind == "container":
            facts.add(("opened" if receptacle.opened else "closed", receptacle.name))
    return frozenset(facts)


def type_members(episode: Episode, catalogue: Catalogue) -> dict[str, tuple[str, ...]]:
    """Every type name mapped to the episode's entities of that type or below (what quantifiers range over)."""
    members: dict[str, list[str]] = {}
    for obj in episode.objects:
        for type_name in catalogue.supertypes[obj.category]:
            members.setdefault(type_name, []).append(obj.id)
    for receptacle in episode.receptacles:
        for type_name in catalogue.supertypes[receptacle.kind]:
            members.setdefault(type_name, []).append(receptacle.name)
    return {type_name: tuple(entities) for type_name, entities in members.items()}


def episode_goal(episode: Episode) -> Expr:
    return from_json(episode.goal)


def goal_instances(goal: Expr, members: dict[str, tuple[str, ...]]) -> int | None:
    """How many entities a goal over every instance of a type ("all the apples") covers; None for any other goal."""
    return len(members.get(goal.type, ())) if isinstance(goal, ForAll) else None
