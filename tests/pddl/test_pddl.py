"""The PDDL files: pyperplan's own parser reads them, and its optimal plans are as long as ours."""

from __future__ import annotations

from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings, strategies as st
from pyperplan.grounding import ground
from pyperplan.heuristics.lm_cut import LmCutHeuristic
from pyperplan.pddl.parser import Parser
from pyperplan.search import astar_search
from unified_planning.model import Problem

from langbench.cli import cli
from langbench.domain import HAND_EMPTY, START, SceneSymbols
from langbench.episodes import Episode
from langbench.episodes.symbolic import episode_goal, episode_symbols, initial_facts, type_members
from langbench.logic import Atom, Expr, evaluate, parse_goal, to_json
from langbench.pddl import DOMAIN_FILE, DomainModel, episode_problem, export_dataset, skill_of
from langbench.pddl.export import dataset_episodes, domain_text, is_compiled, problem_texts
from langbench.pddl.model import ClosedWorldProblem
from langbench.pipeline.generate import GenerateSettings, generate_split
from langbench.episodes.splits import load_splits
from langbench.planning.solve import Verdict, replay, solve
from langbench.planning.task import to_dnf
from langbench.world import load_catalogue
from tests.strategies import goal_trees

CATALOGUE = load_catalogue()
MODEL = DomainModel(CATALOGUE)


@pytest.fixture(scope="module")
def dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    directory = tmp_path_factory.mktemp("pddl") / "train"
    generate_split(GenerateSettings(load_splits()["train"], episodes=3, seed=11, workers=1, shard_size=3), directory)
    return directory


def goal_forms(episode: Episode) -> list[Expr]:
    """One goal of each form the template library uses, over the episode's own objects."""
    first = episode.objects[0]
    category, source = first.category, first.receptacle
    surfaces = [r.name for r in episode.receptacles if r.kind == "surface" and r.name != source]
    target, other = surfaces[0], surfaces[1]
    fridge = next(r.name for r in episode.receptacles if r.kind == "container")
    texts = [
        f"(exists (?x - {category}) (on_top ?x {target}))",
        f"(forall (?x - {category}) (on_top ?x {target}))",
        f"(and (forall (?x - {category}) (not (on_top ?x {source}))) (hand_empty))",
        f"(or (exists (?x - {category}) (inside ?x {fridge})) (exists (?x - {category}) (on_top ?x {other})))",
        f"(or (and (opened {fridge}) (exists (?x - {category}) (on_top ?x {target})))"
        f" (and (not (opened {fridge})) (exists (?x - {category}) (on_top ?x {other}))))",
        f"(and (exists (?x - {category}) (on_top ?x {target})) (not (robot_at {target})) (not (holding {first.id})))",
    ]
    return [parse_goal(text) for text in texts]


def pyperplan_plan(domain: Path, problem: Path) -> list[tuple[str, list[str]]]:
    """pyperplan's optimal plan as (action, arguments) steps."""
    parser = Parser(str(domain), str(problem))
    task = ground(parser.parse_problem(parser.parse_domain()))
    plan = astar_search(task, LmCutHeuristic(task))
    assert plan is not None
    return [(step[0], step[1:]) for step in (op.name.strip("()").split() for op in plan)]


def assert_replays(steps: list[tuple[str, list[str]]], episode: Episode) -> None:
    """The plan, turned into the agent's skills, reaches the goal under the env's own semantics."""
    symbols = episode_symbols(episode)
    skills = tuple(s for s in (skill_of(name, args, symbols.object_category) for name, args in steps) if s is not None)
    states = replay(skills, initial_facts(episode), symbols)
    assert states is not None and evaluate(episode_goal(episode), states[-1], type_members(episode, CATALOGUE))


def our_length(episode: Episode) -> int:
    result = solve(episode_goal(episode), initial_facts(episode), episode_symbols(episode), type_members(episode, CATALOGUE))
    assert result.verdict is Verdict.SOLVED
    return len(result.skills)


def test_export_writes_files_pyperplan_parses_and_solves(dataset: Path, tmp_path: Path) -> None:
    exported = export_dataset(dataset, tmp_path, CATALOGUE)
    assert len(exported) == 3 and (tmp_path / DOMAIN_FILE).exists()
    for item, episode in zip(exported, dataset_episodes(dataset)):
        steps = pyperplan_plan(item.domain, item.problem)
        assert len(steps) == our_length(episode) + item.compiled
        assert_replays(steps, episode)


def test_every_goal_form_compiles_to_what_pyperplan_solves(dataset: Path, tmp_path: Path) -> None:
    model = DomainModel(CATALOGUE)
    episode = next(iter(dataset_episodes(dataset)))
    for index, goal in enumerate(goal_forms(episode)):
        variant = episode.model_copy(update={"goal": to_json(goal), "episode_id": f"form-{index}"})
        problem = episode_problem(model, variant, CATALOGUE)
        own, text = problem_texts(problem)
        domain = tmp_path / f"{index}.domain.pddl"
        domain.write_text(own or domain_text(model))
        (tmp_path / f"{index}.pddl").write_text(text)
        expected = our_length(variant)
        steps = pyperplan_plan(domain, tmp_path / f"{index}.pddl")
        assert len(steps) == expected + is_compiled(problem), goal
        assert_replays(steps, variant)


def test_closed_world_problems_write_what_a_plain_problem_writes(dataset: Path) -> None:
    """ClosedWorldProblem skips unified-planning's grounding of every false fact; the files must not change."""
    episode = next(iter(dataset_episodes(dataset)))
    for index, goal in enumerate(goal_forms(episode)):
        variant = episode.model_copy(update={"goal": to_json(goal), "episode_id": f"form-{index}"})
        problem = episode_problem(MODEL, variant, CATALOGUE)
        plain = problem.clone()
        assert type(problem) is ClosedWorldProblem and type(plain) is Problem
        assert problem_texts(problem) == problem_texts(plain)
        assert "(:init" in problem_texts(problem)[1] and f"(robot_at {START})" in problem_texts(problem)[1]


def test_fast_downward_agrees_on_optimal_length(dataset: Path, tmp_path: Path) -> None:
    pytest.importorskip("up_fast_downward")
    from unified_planning.io import PDDLReader
    from unified_planning.shortcuts import OneshotPlanner, get_environment

    get_environment().credits_stream = None
    episode = next(iter(dataset_episodes(dataset)))
    model = DomainModel(CATALOGUE)
    for index, goal in enumerate(goal_forms(episode)[1:4]):
        variant = episode.model_copy(update={"goal": to_json(goal), "episode_id": f"fd-{index}"})
        problem = episode_problem(model, variant, CATALOGUE)
        own, text = problem_texts(problem)
        (tmp_path / "d.pddl").write_text(own or domain_text(model))
        (tmp_path / "p.pddl").write_text(text)
        parsed = PDDLReader().parse_problem(str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl"))
        with OneshotPlanner(name="fast-downward-opt") as planner:
            plan = planner.solve(parsed).plan
        assert len(plan.actions) == our_length(variant) + is_compiled(problem)
        assert_replays([(a.action.name, [str(p) for p in a.actual_parameters]) for a in plan.actions], variant)


def test_export_pddl_command(dataset: Path, tmp_path: Path) -> None:
    result = CliRunner().invoke(cli, ["export-pddl", str(dataset), "--out", str(tmp_path / "out")], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    assert result.output.startswith("3 problems -> ")
    assert sorted(p.name for p in (tmp_path / "out").glob("*.pddl"))[0] == DOMAIN_FILE
    missing = CliRunner().invoke(cli, ["export-pddl", str(tmp_path / "nowhere"), "--out", str(tmp_path / "x")])
    assert missing.exit_code == 2 and "manifest" in missing.output


TINY_OBJECTS = {"apple_1": "apple", "ball_1": "ball", "cup_1": "cup"}  # one per category: pick(category) is exact
TINY_KINDS = {"sink": "surface", "fridge": "container", "sofa": "surface"}
tiny_objects = st.sampled_from(sorted(TINY_OBJECTS))
tiny_atoms = st.one_of(
    st.builds(lambda o, r: Atom("on_top", (o, r)), tiny_objects, st.sampled_from(["sink", "sofa"])),
    st.builds(lambda o: Atom("inside", (o, "fridge")), tiny_objects),
    st.builds(lambda o: Atom("holding", (o,)), tiny_objects),
    st.builds(lambda r: Atom("robot_at", (r,)), st.sampled_from(sorted(TINY_KINDS))),
    st.sampled_from([Atom("opened", ("fridge",)), Atom("closed", ("fridge",)), Atom("hand_empty", ())]),
)
tiny_goals = goal_trees(tiny_atoms, 5)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(tiny_goals, st.fixed_dictionaries({o: st.sampled_from(sorted(TINY_KINDS)) for o in TINY_OBJECTS}))
def test_compiled_goals_keep_their_optimal_length(tmp_path: Path, goal: Expr, places: dict[str, str]) -> None:
    """Random and/or/not goals on a tiny scene: pyperplan on the written PDDL agrees with our search."""
    symbols = SceneSymbols(TINY_OBJECTS, frozenset({"fridge"}), tuple(TINY_KINDS))
    initial = frozenset({("robot_at", START), HAND_EMPTY, ("closed", "fridge")} | {
        ("inside" if where == "fridge" else "on_top", obj, where) for obj, where in places.items()
    })
    members = {category: (obj,) for obj, category in TINY_OBJECTS.items()}
    ours = solve(goal, initial, symbols, members)
    if ours.verdict is not Verdict.SOLVED:
        return
    problem = MODEL.problem("tiny", TINY_OBJECTS, TINY_KINDS, initial, to_dnf(goal))
    own, text = problem_texts(problem)
    (tmp_path / "d.pddl").write_text(own or domain_text(MODEL))
    (tmp_path / "p.pddl").write_text(text)
    steps = pyperplan_plan(tmp_path / "d.pddl", tmp_path / "p.pddl")
    assert len(steps) == len(ours.skills) + is_compiled(problem)
    skills = tuple(s for s in (skill_of(name, args, TINY_OBJECTS) for name, args in steps) if s is not None)
    states = replay(skills, initial, symbols)
    assert states is not None and evaluate(goal, states[-1], members)
