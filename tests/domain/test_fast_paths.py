"""The fast paths agree with the one reference, the skill table read by `domain.attempt_skill`, on random states and skills.

Three layers re-implement the standard skills for speed: `apply_skill` on frozen fact sets
(domain/fast.py), the environment's indexed SkillState (env/state.py) and the search's compact
states (planning/search.py). Hypothesis draws scenes, consistent states (robot anywhere, hand empty
or full, doors open or shut) and skills, the absent ones included.
"""

from __future__ import annotations

from hypothesis import given, settings, strategies as st

from langbench.domain import HAND_EMPTY, START, Failure, SceneSymbols, attempt_skill, parse_skill
from langbench.domain.fast import FAST
from langbench.env.state import SkillState
from langbench.logic import Fact
from langbench.planning.clauses import HELD, NOWHERE, State
from langbench.planning.search import SkillTask
from tests.domain.strategies import CATEGORIES, scenes, skills


def apply_skill(facts: frozenset[Fact], skill: str, symbols: SceneSymbols) -> frozenset[Fact] | None:
    """The reference transition, None for a failure."""
    outcome = attempt_skill(facts, skill, symbols)
    return None if isinstance(outcome, Failure) else outcome


@settings(max_examples=300, deadline=None)
@given(st.data())
def test_the_env_state_follows_the_table(data: st.DataObject) -> None:
    """The same failure (the feedback line's reason) and the same facts, step after step."""
    facts, symbols = data.draw(scenes())
    state = SkillState(facts, symbols)
    for skill in data.draw(st.lists(skills(symbols), min_size=1, max_size=6)):
        expected = attempt_skill(facts, skill, symbols)
        failure = state.apply(*parse_skill(skill))
        assert failure == (expected if isinstance(expected, Failure) else None), skill
        facts = facts if isinstance(expected, Failure) else expected
        assert frozenset(state.facts) == facts, skill


@settings(max_examples=300, deadline=None)
@given(st.data())
def test_the_frozen_fast_path_follows_the_table(data: st.DataObject) -> None:
    facts, symbols = data.draw(scenes())
    for skill in data.draw(st.lists(skills(symbols), min_size=1, max_size=6)):
        name, argument = parse_skill(skill)
        expected = apply_skill(facts, skill, symbols)
        assert FAST[name](facts, argument, symbols) == expected, skill
        facts = expected or facts


def _facts_of(task: SkillTask, state: State, symbols: SceneSymbols) -> frozenset[Fact]:
    """The fact state a compact state stands for (every object tracked)."""
    robot, held, opened, positions = state
    layout = task.layout
    facts: set[Fact] = {("robot_at", START if robot == layout.start else layout.receptacles[robot])}
    facts.add(HAND_EMPTY if held == NOWHERE else ("holding", task.objects[held]))
    for index, name in enumerate(layout.receptacles):
        bit = layout.container_bit[index]
        if bit:
            facts.add(("opened" if opened & bit else "closed", name))
    for obj, place in zip(task.objects, positions):
        if place != HELD:
            name = layout.receptacles[place]
            facts.add(("inside" if name in symbols.containers else "on_top", obj, name))
    return frozenset(facts)


@settings(max_examples=300, deadline=None)
@given(scenes())
def test_the_search_successors_are_apply_skill(scene: tuple[frozenset[Fact], SceneSymbols]) -> None:
    """Each successor is apply_skill's state; each skill that changes the state is a successor, or a nav pruned as alike."""
    facts, symbols = scene
    task = SkillTask.build([], facts, symbols, list(symbols.object_category))
    assert _facts_of(task, task.start, symbols) == facts
    successors = dict(task.successors(task.start))
    for skill, state in successors.items():
        assert apply_skill(facts, skill, symbols) == _facts_of(task, state, symbols), skill
    everything = [f"{verb}({r})" for r in symbols.receptacles for verb in ("nav", "place", "open", "close")]
    everything += [f"pick({c})" for c in CATEGORIES]
    layout = task.layout
    robot, _, opened, positions = task.start
    listed_kinds = {(layout.container_bit[layout.index(s[4:-1])], bool(opened & layout.container_bit[layout.index(s[4:-1])]))
                    for s in successors if s.startswith("nav(")}
    for skill in everything:
        after = apply_skill(facts, skill, symbols)
        if after is None or after == facts or skill in successors:
            continue
        assert skill.startswith("nav("), skill  # only navs are pruned, and only to a receptacle like one listed
        target = layout.index(skill[4:-1])
        bit = layout.container_bit[target]
        assert target not in positions and target not in task.named and (bit, bool(opened & bit)) in listed_kinds, skill
