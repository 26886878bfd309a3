"""The release's plans, stored as per-step states, turned into langbench skills that replay.

The release keeps, for each step of its plan, the facts true after it; the skill is read off
what changed: a new holding(o) is a pick, holding(o) turning into on_top(o, r) a place on r, a
new opened_/closed_fridge an open or close, and anything else a navigation.
The release's robot reaches every receptacle near its base, so a navigation there stands near
several; here it goes to the receptacle the next manipulation acts at (else the first one it
stands near). The release also picks and places without a navigation in between, and into
closed drawers; langbench's skills need the robot at the receptacle and a container open, so
the missing nav(r) or open(r) is inserted before such a step and counted: every imported plan
replays under langbench's skills, and its length stays traceable to the release's.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from langbench.importers.llarp_goal import parse_call
from langbench.importers.llarp_names import ReleaseFormatError, receptacle
from langbench.logic import Fact
from langbench.planning.skills import SceneSymbols, apply_skill, robot_location

_STATE_CHANGE = {"opened_fridge": "open", "closed_fridge": "close", "opened_drawer": "open", "closed_drawer": "close"}


@dataclass(frozen=True)
class RebuiltPlan:
    skills: tuple[str, ...]
    subgoals: tuple[tuple[Fact, ...], ...]
    release_steps: int
    inserted: int  # nav / open skills added so the plan replays under langbench's skills


def _facts(state: Sequence[str]) -> set[tuple[str, ...]]:
    return {(name, *arguments) for name, arguments in map(parse_call, state)}


def release_steps(subgoals: Sequence[Sequence[str]], start: Sequence[str]) -> list[tuple[str, ...]]:
    """Per release step: ('pick', instance) | ('place', instance, surface) | ('open'|'close', name) | ('nav', *surfaces)."""
    steps: list[tuple[str, ...]] = []
    before = _facts(start)
    for state in subgoals:
        after = _facts(state)
        new = after - before
        picked = [fact[1] for fact in new if fact[0] == "holding"]
        placed = [fact for fact in new if fact[0] == "on_top" and ("holding", fact[1]) in before]
        toggled = [fact for fact in new if fact[0] in _STATE_CHANGE]
        if picked:
            steps.append(("pick", picked[0]))
        elif placed:
            steps.append(("place", placed[0][1], placed[0][2]))
        elif toggled:
            steps.append((_STATE_CHANGE[toggled[0][0]], toggled[0][1]))
        else:
            steps.append(("nav", *[fact[1] for fact in sorted(after) if fact[0] == "robot_at"]))
        before = after
    return steps


def _where(facts: frozenset[Fact], object_id: str) -> str | None:
    for fact in facts:
        if fact[0] in ("on_top", "inside") and fact[1] == object_id:
            return fact[2]
    return None


def rebuild_plan(subgoals: Sequence[Sequence[str]], start: Sequence[str], objects: Mapping[str, str],
                 initial: frozenset[Fact], symbols: SceneSymbols) -> RebuiltPlan:
    """Translate the release's steps into skills, inserting nav / open where langbench's skills need them."""
    steps = release_steps(subgoals, start)
    facts = initial
    skills: list[str] = []
    subgoal_facts: list[tuple[Fact, ...]] = []
    inserted = 0

    def emit(skill: str) -> None:
        nonlocal facts
        after = apply_skill(facts, skill, symbols)
        skills.append(skill)
        subgoal_facts.append(tuple(sorted(after - facts)) if after is not None else ())
        facts = after if after is not None else facts

    def need(step: tuple[str, ...]) -> str | None:
        """The receptacle a manipulation step acts at."""
        if step[0] == "pick":
            return _where(facts, objects.get(step[1], ""))
        if step[0] == "place":
            return receptacle(step[2])
        return receptacle(step[1])

    for index, step in enumerate(steps):
        if step[0] == "nav":
            candidates = [name for name in map(receptacle, step[1:]) if name]
            upcoming = next((s for s in steps[index + 1:] if s[0] != "nav"), None)
            wanted = need(upcoming) if upcoming else None
            target = wanted or (candidates[0] if candidates else robot_location(facts))
            emit(f"nav({target})")
            continue
        at = need(step)
        if at is None:
            raise ReleaseFormatError(f"plan step {index + 1} {step} acts at a receptacle langbench does not model")
        if robot_location(facts) != at:
            emit(f"nav({at})")
            inserted += 1
        if step[0] in ("pick", "place") and at in symbols.containers and ("closed", at) in facts:
            emit(f"open({at})")
            inserted += 1
        if step[0] == "pick":
            emit(f"pick({symbols.object_category.get(objects.get(step[1], ''), step[1])})")
        else:
            emit(f"{step[0]}({at})")
    return RebuiltPlan(tuple(skills), tuple(subgoal_facts), len(steps), inserted)
