"""The release's plans read as langbench skills, replayed the release's looser way, and our optimal plan.

The release keeps, for each step of its plan, the facts true after it; the skill is read off
what changed: a new holding(o) is a pick, holding(o) turning into on_top(o, r) a place on r, a
new opened_/closed_fridge an open or close, and anything else a navigation. The release's robot
reaches every receptacle near its base, so a navigation there stands near several: it is read as
the receptacle the next manipulation acts at when it stands near that one or the manipulation comes
right after it, else the one among them the goal sends the robot to, else the first it stands near
(standing near none: the next manipulation's receptacle, else where it was).

- release_skills: the release's plan, one skill per release step, nothing added (Episode.release_plan).
- release_replay: that plan with what the release's robot does without a skill of its own made
  explicit (a nav before a pick or place away from where it stands, an open before one in a
  closed container); what `validate` reports about the release's plans is read off this replay.
- optimal_plan: what an imported episode stores as plan and subgoals, found by our planner for
  the imported start state and goal, so that imports behave in the environment like generated
  episodes. A goal the release made true at the start gets the shortest plan that leaves it true
  after one skill (the environment counts success after a skill, not before the first).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from langbench.domain import SceneSymbols, accessible_objects, apply_skill, parse_skill, robot_location
from langbench.importers.llarp_goal import parse_call
from langbench.importers.llarp_names import ReleaseFormatError, receptacle
from langbench.logic import Expr, Fact, evaluate
from langbench.planning.solve import PlanResult, Verdict, solve

_STATE_CHANGE = {"opened_fridge": "open", "closed_fridge": "close", "opened_drawer": "open", "closed_drawer": "close"}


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


def _named(name: str, index: int) -> str:
    place = receptacle(name)
    if place is None:
        raise ReleaseFormatError(f"plan step {index + 1} acts at {name!r}, a receptacle langbench does not model")
    return place


def release_skills(subgoals: Sequence[Sequence[str]], start: Sequence[str], objects: Mapping[str, str],
                   category: Mapping[str, str], resting: Mapping[str, str], goal_places: frozenset[str]) -> tuple[str, ...]:
    """The release's plan as langbench skills, one per step; objects maps instances to ids, resting ids to receptacles."""
    steps = release_steps(subgoals, start)
    where = dict(resting)
    held: str | None = None
    previous: str | None = None  # where the last navigation went
    skills: list[str] = []

    def acts_at(step: tuple[str, ...], index: int) -> str | None:
        if step[0] == "pick":
            return where.get(objects.get(step[1], ""))
        return _named(step[2] if step[0] == "place" else step[1], index)

    for index, step in enumerate(steps):
        if step[0] == "nav":
            candidates = [name for name in map(receptacle, step[1:]) if name]
            after = next((i for i in range(index + 1, len(steps)) if steps[i][0] != "nav"), None)
            wanted = acts_at(steps[after], after) if after is not None else None
            goal_side = [name for name in candidates if name in goal_places]
            reached = wanted is not None and (wanted in candidates or after == index + 1)
            target = wanted if reached else next(iter(goal_side + candidates), wanted or previous)
            if target is None:
                raise ReleaseFormatError(f"plan step {index + 1} navigates near no receptacle langbench models")
            skills.append(f"nav({target})")
            previous = target
        elif step[0] == "pick":
            held = objects.get(step[1])
            if held is None:
                raise ReleaseFormatError(f"plan step {index + 1} picks {step[1]!r}, not an object of the episode")
            where.pop(held, None)
            skills.append(f"pick({category[held]})")
        elif step[0] == "place":
            place = _named(step[2], index)
            if held is not None:
                where[held] = place
            held = None
            skills.append(f"place({place})")
        else:
            skills.append(f"{step[0]}({_named(step[1], index)})")
    return tuple(skills)


@dataclass(frozen=True)
class ReleaseReplay:
    skills: tuple[str, ...]  # the release's plan with the implicit navs and opens made explicit
    final: frozenset[Fact]  # the state after the last skill that could be applied
    problem: str | None  # the first step that cannot be done even so, or None


def _holding_receptacle(facts: frozenset[Fact], category: str, symbols: SceneSymbols) -> str | None:
    """The first receptacle (house order) holding an object of `category`, where a pick of it would be sent."""
    for name in symbols.receptacles:
        if any(fact[0] in ("on_top", "inside") and fact[2] == name and symbols.object_category.get(fact[1]) == category
               for fact in facts):
            return name
    return None


def release_replay(plan: Sequence[str], initial: frozenset[Fact], symbols: SceneSymbols) -> ReleaseReplay:
    """Replay the release's plan as its robot would: reaching what it manipulates, opening what is closed."""
    facts, skills = initial, []
    for index, skill in enumerate(plan):
        kind, argument = parse_skill(skill)
        here = robot_location(facts)
        target = here if kind in ("nav", "pick") else argument
        if kind == "pick" and not any(symbols.object_category[o] == argument for o in accessible_objects(facts, here, symbols)):
            target = _holding_receptacle(facts, argument, symbols) or here
        needed = []
        if kind != "nav" and target != here:
            needed.append(f"nav({target})")
        if kind in ("pick", "place") and target in symbols.containers and ("closed", target) in facts:
            needed.append(f"open({target})")
        for step in (*needed, skill):
            after = apply_skill(facts, step, symbols)
            if after is None:
                return ReleaseReplay(tuple(skills), facts, f"release step {index + 1} {skill} cannot be done here")
            facts = after
            skills.append(step)
    return ReleaseReplay(tuple(skills), facts, None)


def _one_skill_keeping(goal: Expr, initial: frozenset[Fact], symbols: SceneSymbols,
                       members: Mapping[str, tuple[str, ...]]) -> PlanResult:
    """The first single skill (navigations first, in house order) after which a goal true at the start still holds."""
    categories = sorted(set(symbols.object_category.values()))
    candidates = [*(f"nav({r})" for r in symbols.receptacles), *(f"pick({c})" for c in categories),
                  *(f"{kind}({r})" for kind in ("place", "open", "close") for r in symbols.receptacles)]
    for skill in candidates:
        after = apply_skill(initial, skill, symbols)
        if after is not None and evaluate(goal, after, members):
            return PlanResult(Verdict.SOLVED, (skill,), (tuple(sorted(after - initial)),))
    return PlanResult(Verdict.UNSOLVABLE)


def optimal_plan(goal: Expr, initial: frozenset[Fact], symbols: SceneSymbols, members: Mapping[str, tuple[str, ...]]) -> PlanResult:
    """Our planner's optimal plan; for a goal already true, the one skill that keeps it true."""
    result = solve(goal, initial, symbols, members)
    if result.verdict is Verdict.ALREADY_TRUE:
        result = _one_skill_keeping(goal, initial, symbols, members)
    return result
