"""The skill search: optimal against brute force on tiny scenes, equal to the pyperplan reference, pruning sound."""

from __future__ import annotations

from collections import deque

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from langbench.domain import HAND_EMPTY, START, SceneSymbols, apply_skill
from langbench.logic import And, Atom, Expr, Fact, Not, Or, evaluate, parse_goal
from langbench.planning.solve import MAX_STEPS, Verdict, replay, solve, solve_with_pyperplan
from tests.strategies import goal_trees

OBJECTS = {"apple_1": "apple", "apple_2": "apple", "cup_1": "cup", "ball_1": "ball"}
SURFACES = ("sink", "sofa")
CONTAINERS = ("fridge",)
RECEPTACLES = ("sink", "fridge", "sofa")
GROUPS = {"apple": "fruit", "cup": "kitchenware", "ball": "toy"}


def tiny_scene(
    places: dict[str, str], fridge_open: bool = False, receptacles: tuple[str, ...] = RECEPTACLES,
) -> tuple[frozenset[Fact], SceneSymbols, dict[str, tuple[str, ...]]]:
    """Start facts, symbols and type members for the objects of `places` (object id -> receptacle)."""
    symbols = SceneSymbols({o: OBJECTS[o] for o in places}, frozenset(CONTAINERS), receptacles)
    facts: set[Fact] = {("robot_at", START), HAND_EMPTY, ("opened" if fridge_open else "closed", "fridge")}
    for obj, where in places.items():
        facts.add(("inside" if where in CONTAINERS else "on_top", obj, where))
    members: dict[str, list[str]] = {}
    for obj in sorted(places):
        for type_name in (OBJECTS[obj], GROUPS[OBJECTS[obj]], "pickable_object"):
            members.setdefault(type_name, []).append(obj)
    for name in receptacles:
        kind = "container" if name in CONTAINERS else "surface"
        for type_name in (kind, "receptacle"):
            members.setdefault(type_name, []).append(name)
    return frozenset(facts), symbols, {k: tuple(v) for k, v in members.items()}


def all_skills(symbols: SceneSymbols) -> list[str]:
    categories = sorted(set(symbols.object_category.values()))
    skills = [f"nav({r})" for r in symbols.receptacles] + [f"place({r})" for r in symbols.receptacles]
    skills += [f"pick({c})" for c in categories]
    skills += [f"{verb}({c})" for c in sorted(symbols.containers) for verb in ("open", "close")]
    return skills


def brute_force_length(goal: Expr, initial: frozenset[Fact], symbols: SceneSymbols, members: dict[str, tuple[str, ...]], limit: int) -> int | None:
    """The length of a shortest skill sequence reaching the goal, by breadth-first search over every skill."""
    skills = all_skills(symbols)
    depth = {initial: 0}
    queue = deque([initial])
    while queue:
        state = queue.popleft()
        if evaluate(goal, state, members):
            return depth[state]
        if depth[state] == limit:
            continue
        for skill in skills:
            after = apply_skill(state, skill, symbols)
            if after is not None and after not in depth:
                depth[after] = depth[state] + 1
                queue.append(after)
    return None


PLACES = ("sink", "sofa", "fridge")
objects = st.sampled_from([*sorted(OBJECTS), "?x"])  # ?x: bound by a quantifier, or a fact never true
surfaces = st.sampled_from(["sink", "sofa"])
atoms = st.one_of(
    st.builds(lambda o, r: Atom("on_top", (o, r)), objects, surfaces),
    st.builds(lambda o: Atom("inside", (o, "fridge")), objects),
    st.builds(lambda o: Atom("holding", (o,)), objects),
    st.sampled_from([Atom("opened", ("fridge",)), Atom("closed", ("fridge",)), Atom("hand_empty", ())]),
    st.builds(lambda r: Atom("robot_at", (r,)), st.sampled_from(RECEPTACLES)),
)
trees = goal_trees(atoms, 5, st.just("?x"), st.sampled_from(["apple", "fruit", "pickable_object"]),
                   st.sampled_from(["apple", "cup", "pickable_object"]))
placements = st.fixed_dictionaries({obj: st.sampled_from(PLACES) for obj in OBJECTS})

FORMS = [
    "(exists (?x - apple) (on_top ?x sofa))",
    "(forall (?x - apple) (inside ?x fridge))",
    "(and (exists (?x - cup) (on_top ?x sofa)) (exists (?y - ball) (inside ?y fridge)))",
    "(forall (?x - fruit) (not (on_top ?x sink)))",
    "(or (exists (?x - cup) (inside ?x fridge)) (exists (?x - ball) (on_top ?x sink)))",
    "(and (closed fridge) (exists (?x - apple) (inside ?x fridge)))",
    "(or (and (opened fridge) (exists (?x - cup) (on_top ?x sofa)))"
    " (and (closed fridge) (exists (?x - ball) (on_top ?x sofa)) (forall (?y - cup) (on_top ?y sink))))",
    "(and (exists (?x - apple) (holding ?x)) (robot_at sofa))",
]


def _length(result) -> int | None:
    """Plan length, 0 when the goal already holds, None when there is no plan."""
    return len(result.skills) if result.verdict in (Verdict.SOLVED, Verdict.ALREADY_TRUE) else None


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(trees, placements, st.booleans(), st.lists(st.integers(0, 40), max_size=6))
def test_plan_is_optimal_and_replays(goal, places, fridge_open, prefix) -> None:
    """From the start or from wherever a few random skills lead (hand possibly full)."""
    initial, symbols, members = tiny_scene(places, fridge_open)
    skills = all_skills(symbols)
    for index in prefix:
        initial = apply_skill(initial, skills[index % len(skills)], symbols) or initial
    result = solve(goal, initial, symbols, members, max_steps=12)
    shortest = brute_force_length(goal, initial, symbols, members, limit=12)
    assert _length(result) == shortest
    if shortest:
        states = replay(result.skills, initial, symbols)
        assert states is not None and evaluate(goal, states[-1], members)
        assert [set(s) for s in result.subgoals] == [set(b - a) for a, b in zip(states, states[1:])]


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(trees, placements, st.booleans())
def test_empty_alike_receptacles_share_one_nav_without_losing_optimality(goal, places, fridge_open) -> None:
    places = {obj: where for obj, where in places.items() if obj != "ball_1"}
    initial, symbols, members = tiny_scene(places, fridge_open, ("chair", *RECEPTACLES, "tv_stand"))
    result = solve(goal, initial, symbols, members, max_steps=10)
    assert _length(result) == brute_force_length(goal, initial, symbols, members, limit=10)


conjunctions = st.lists(st.one_of(atoms, st.builds(Not, atoms)), min_size=2, max_size=4).map(lambda c: And(tuple(c)))
wide = ("chair", *RECEPTACLES, "tv_stand")


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(conjunctions, st.fixed_dictionaries({o: st.sampled_from(wide) for o in ("apple_1", "apple_2", "cup_1")}),
       st.booleans(), st.lists(st.integers(0, 40), max_size=8))
def test_several_moves_at_once_are_optimal(goal, places, fridge_open, prefix) -> None:
    """Several objects to carry, clear or hold: where the nav bound counts carries and arrivals."""
    initial, symbols, members = tiny_scene(places, fridge_open, wide)
    skills = all_skills(symbols)
    for index in prefix:
        initial = apply_skill(initial, skills[index % len(skills)], symbols) or initial
    result = solve(goal, initial, symbols, members, max_steps=14)
    assert _length(result) == brute_force_length(goal, initial, symbols, members, limit=14)


@settings(max_examples=80, deadline=None)
@given(trees, placements, st.booleans())
def test_pruned_and_unpruned_plans_have_equal_length(goal, places, fridge_open) -> None:
    initial, symbols, members = tiny_scene(places, fridge_open)
    pruned = solve(goal, initial, symbols, members, prune=True)
    full = solve(goal, initial, symbols, members, prune=False)
    assert pruned.verdict == full.verdict
    assert len(pruned.skills) == len(full.skills)


@pytest.mark.parametrize("text", FORMS)
@pytest.mark.parametrize("fridge_open", [False, True])
def test_every_goal_form_matches_brute_force_and_pyperplan(text: str, fridge_open: bool) -> None:
    goal = parse_goal(text)
    places = {"apple_1": "sink", "apple_2": "fridge", "cup_1": "sink", "ball_1": "sofa"}
    initial, symbols, members = tiny_scene(places, fridge_open)
    ours = solve(goal, initial, symbols, members)
    reference = solve_with_pyperplan(goal, initial, symbols, members)
    shortest = brute_force_length(goal, initial, symbols, members, limit=14)
    assert ours.verdict is reference.verdict
    assert _length(ours) == _length(reference) == shortest


def test_verdicts() -> None:
    places = {"apple_1": "sink", "cup_1": "fridge"}
    initial, symbols, members = tiny_scene(places)
    assert solve(parse_goal("(on_top apple_1 sink)"), initial, symbols, members).verdict is Verdict.ALREADY_TRUE
    impossible = parse_goal("(and (holding apple_1) (holding cup_1))")
    assert solve(impossible, initial, symbols, members).verdict is Verdict.UNSOLVABLE
    assert solve(parse_goal("(on_top apple_1 fridge)"), initial, symbols, members).verdict is Verdict.UNSOLVABLE
    assert solve(parse_goal("(robot_at start)"), initial, symbols, members).verdict is Verdict.ALREADY_TRUE
    far = parse_goal("(and (on_top cup_1 sofa) (on_top apple_1 sofa) (closed fridge))")
    assert len(solve(far, initial, symbols, members).skills) == 10
    assert solve(far, initial, symbols, members, max_steps=9).verdict is Verdict.TOO_LONG
    assert MAX_STEPS == 32
    wide = And(tuple(Or((Atom("on_top", (f"x{i}", "sink")), Atom("on_top", (f"x{i}", "sofa")))) for i in range(13)))
    assert solve(wide, initial, symbols, members).verdict is Verdict.GOAL_TOO_LARGE


def test_clutter_never_enters_the_search() -> None:
    places = {"apple_1": "sink", "apple_2": "sofa", "cup_1": "sink", "ball_1": "sofa"}
    initial, symbols, members = tiny_scene(places)
    from langbench.logic import ground_quantifiers
    from langbench.planning.task import relevant_objects

    goal = parse_goal("(exists (?x - cup) (on_top ?x sofa))")
    assert relevant_objects(ground_quantifiers(goal, members), symbols) == ["cup_1"]
    fruit = parse_goal("(forall (?x - fruit) (on_top ?x sofa))")
    assert relevant_objects(ground_quantifiers(fruit, members), symbols) == ["apple_1", "apple_2"]
    hand = parse_goal("(not (hand_empty))")
    assert len(relevant_objects(ground_quantifiers(hand, members), symbols)) == 4


def test_replan_check_flags_a_stored_plan_that_is_not_optimal(tmp_path) -> None:
    from langbench.episodes import read_manifest, read_shard
    from langbench.pipeline.generate import GenerateSettings, generate_split
    from langbench.episodes.splits import load_splits
    from langbench.validate.replan import replan_check
    from langbench.world import load_catalogue

    catalogue = load_catalogue()
    generate_split(GenerateSettings(load_splits()["train"], episodes=2, seed=3, workers=1, shard_size=2), tmp_path)
    episode = next(iter(read_shard(tmp_path / read_manifest(tmp_path).shards[0].file)))
    assert replan_check(episode, catalogue) is None
    detour = episode.model_copy(update={"plan": [episode.plan[0], *episode.plan]})
    assert replan_check(detour, catalogue) == f"stored plan has {len(detour.plan)} steps, the optimal plan {len(episode.plan)}"


def test_every_failed_verdict_rejects_under_its_own_name() -> None:
    """The manifest counts a planning rejection under the verdict's string, as it did before reasons were one enum."""
    failed = [verdict for verdict in Verdict if verdict is not Verdict.SOLVED]
    assert [verdict.rejection.value for verdict in failed] == [verdict.value for verdict in failed]
    assert len({verdict.rejection for verdict in failed}) == len(failed)
    with pytest.raises(ValueError):
        Verdict.SOLVED.rejection
