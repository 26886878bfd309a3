"""Adding a skill is a new row of the skill table, nothing else: a toy wipe(receptacle) in a test-local copy.

wipe needs the robot at the receptacle with its hand empty and makes clean(receptacle) true. The
copy of the table is passed to each derived model; no file of the package knows wipe, yet the
planner plans with it, the PDDL domain holds it, the env's state and the Gymnasium env execute it
(with the feedback line's reasons) and the prompt teaches it.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
from pyperplan.grounding import ground
from pyperplan.heuristics.lm_cut import LmCutHeuristic
from pyperplan.pddl.parser import Parser
from pyperplan.search import astar_search

from langbench.domain import DOMAIN, HAND_EMPTY, PREDICATES, START, Condition, Failure, SceneSymbols, Skill, action_space_names
from langbench.env import LanguageRearrangementEnv
from langbench.env.actions import build_actions
from langbench.runs.llm.parser import SkillParser
from langbench.runs.llm.prompt import Prompt
from langbench.env.observe import Observer
from langbench.env.state import SkillState
from langbench.episodes import Episode
from langbench.episodes.splits import load_splits
from langbench.logic import And, Atom
from langbench.logic.evaluate import holds
from langbench.pddl import DomainModel, skill_of
from langbench.pddl.export import dataset_episodes, domain_text, problem_texts
from langbench.pipeline.generate import GenerateSettings, generate_split
from langbench.planning.solve import Verdict, solve
from langbench.planning.task import to_dnf
from langbench.world import load_catalogue
from langbench.world.catalogue import RECEPTACLE

CATALOGUE = load_catalogue()
WIPE = Skill(
    "wipe", (("r", RECEPTACLE),), "r",
    (Condition((RECEPTACLE, "r"), Failure.NOT_IN_SCENE), Condition(("robot_at", "r"), Failure.NOT_THERE),
     Condition(("hand_empty",), Failure.HAND_FULL)),
    (("clean", "r"),), (),
    "wipe(receptacle): wipe the receptacle you stand at", ("clean", "scrub"),
)
WITH_WIPE = dataclasses.replace(DOMAIN, skills=(*DOMAIN.skills, WIPE), predicates={**PREDICATES, "clean": (("r", RECEPTACLE),)})

SYMBOLS = SceneSymbols({"apple_1": "apple", "cup_1": "cup"}, frozenset({"fridge"}), ("sink", "fridge", "sofa"))
INITIAL = frozenset({("robot_at", START), HAND_EMPTY, ("closed", "fridge"), ("on_top", "apple_1", "sink"), ("on_top", "cup_1", "sofa")})
GOAL = And((Atom("clean", ("sofa",)), Atom("on_top", ("apple_1", "sofa"))))
MEMBERS = {"apple": ("apple_1",), "cup": ("cup_1",)}
PLAN = ("nav(sink)", "pick(apple)", "nav(sofa)", "place(sofa)", "wipe(sofa)")  # the one optimal plan: wiping needs the hand empty


@pytest.fixture(scope="module")
def episode(tmp_path_factory: pytest.TempPathFactory) -> Episode:
    directory = tmp_path_factory.mktemp("wipe") / "train"
    generate_split(GenerateSettings(load_splits()["train"], episodes=1, seed=3, workers=1, shard_size=1), directory)
    return next(iter(dataset_episodes(directory)))


def test_the_planner_plans_with_it() -> None:
    result = solve(GOAL, INITIAL, SYMBOLS, MEMBERS, domain=WITH_WIPE)
    assert result.verdict is Verdict.SOLVED and result.skills == PLAN
    assert result.subgoals[-1] == (("clean", "sofa"),)
    assert solve(GOAL, INITIAL, SYMBOLS, MEMBERS).verdict is Verdict.UNSOLVABLE  # the standard table cannot clean


def test_the_pddl_domain_contains_it_and_pyperplan_plans_with_it(tmp_path: Path) -> None:
    model = DomainModel(CATALOGUE, domain=WITH_WIPE)
    text = domain_text(model)
    assert "(:action wipe" in text and "(clean ?r)" in text and "(:action wipe" not in domain_text(DomainModel(CATALOGUE))
    problem = model.problem("wipe", SYMBOLS.object_category, {"sink": "surface", "fridge": "container", "sofa": "surface"},
                            INITIAL, to_dnf(GOAL))
    (tmp_path / "domain.pddl").write_text(text)
    (tmp_path / "problem.pddl").write_text(problem_texts(problem)[1])
    parser = Parser(str(tmp_path / "domain.pddl"), str(tmp_path / "problem.pddl"))
    task = ground(parser.parse_problem(parser.parse_domain()))
    steps = [op.name.strip("()").split() for op in astar_search(task, LmCutHeuristic(task))]
    assert tuple(skill_of(step[0], step[1:], SYMBOLS.object_category, WITH_WIPE) for step in steps) == PLAN


def test_the_env_executes_it() -> None:
    actions = {a.name: a for a in build_actions(CATALOGUE, WITH_WIPE)}
    names = action_space_names(CATALOGUE, WITH_WIPE)
    assert names[:-1] == action_space_names(CATALOGUE)[:-1] + [f"wipe({r})" for r in CATALOGUE.receptacles] and names[-1] == "STOP"
    state = SkillState(INITIAL, SYMBOLS, WITH_WIPE)
    observer = Observer(CATALOGUE)
    wipe = actions["wipe(sofa)"]
    assert observer.failure(wipe, state.apply(wipe.verb, wipe.argument), state) == "wipe(sofa) failed: you are not at the sofa."
    for skill in PLAN[:3]:
        assert state.apply(actions[skill].verb, actions[skill].argument) is None, skill
    assert state.apply(wipe.verb, wipe.argument) is Failure.HAND_FULL
    for skill in PLAN[3:]:
        assert state.apply(actions[skill].verb, actions[skill].argument) is None, skill
    assert holds(GOAL, frozenset(state.facts)) and state.location == "sofa" and state.visible() == {"apple": ("apple_1",), "cup": ("cup_1",)}


def test_the_gym_env_steps_it(episode: Episode) -> None:
    env = LanguageRearrangementEnv([episode], domain=WITH_WIPE)
    env.reset(options={"episode_index": 0})
    here = env.facts()
    receptacle = sorted(r.name for r in episode.receptacles if ("robot_at", r.name) not in here)[0]
    _, _, _, _, info = env.step(env.action_names.index(f"wipe({receptacle})"))
    assert f"wipe({receptacle}) failed: you are not at the" in info["feedback"]  # the table's precondition, in the env
    env.step(env.action_names.index(f"nav({receptacle})"))
    _, _, _, _, info = env.step(env.action_names.index(f"wipe({receptacle})"))
    assert ("clean", receptacle) in env.facts() and "failed" not in info["feedback"]
    assert not any("wipe(" in name for name in LanguageRearrangementEnv([episode]).action_names)


def test_the_gym_env_ends_at_the_tables_budget(episode: Episode) -> None:
    env = LanguageRearrangementEnv([episode], domain=dataclasses.replace(WITH_WIPE, budget=3))
    env.reset(options={"episode_index": 0})
    wipe = env.action_names.index(f"wipe({episode.receptacles[0].name})")
    assert [env.step(wipe)[3] for _ in range(3)] == [False, False, True]


def test_the_prompt_teaches_it_and_the_parser_reads_it(episode: Episode) -> None:
    system = Prompt.load(None).messages(episode, CATALOGUE, domain=WITH_WIPE)[0]["content"]
    assert "- wipe(receptacle): wipe the receptacle you stand at\n- STOP" in system
    assert "wipe(" not in Prompt.load(None).messages(episode, CATALOGUE)[0]["content"]
    parser = SkillParser(CATALOGUE, action_space_names(CATALOGUE, WITH_WIPE), WITH_WIPE)
    assert parser.parse("navigate(sofa)\nscrub(the sofa)\nwipe(sink)\nSTOP").skills == ("nav(sofa)", "wipe(sofa)", "wipe(sink)", "STOP")
