"""The standard skills on frozen fact sets, written out by hand for speed: what `apply_skill` runs for the benchmark's own table.

The reference `attempt_skill` reads the skill table at every step: 80 us a random skill against 13 us
here. Plan replay (every generated episode's check, validation, failure diagnosis) through it made
bench/planning.py's median episode about 50% slower. A fast path, kept for speed: tests/domain/test_fast_paths.py holds it to
`attempt_skill` on random states and skills (hypothesis).
"""

from __future__ import annotations

from collections.abc import Callable

from langbench.domain.facts import HAND_EMPTY, START, held_object, robot_location
from langbench.domain.scene import SceneSymbols
from langbench.logic import Fact

Transition = Callable[[frozenset[Fact], str, SceneSymbols], "frozenset[Fact] | None"]


def _nav(facts: frozenset[Fact], argument: str, symbols: SceneSymbols) -> frozenset[Fact] | None:
    if argument not in symbols.receptacles:
        return None
    return (facts - {("robot_at", robot_location(facts))}) | {("robot_at", argument)}


def _pick(facts: frozenset[Fact], argument: str, symbols: SceneSymbols) -> frozenset[Fact] | None:
    here = robot_location(facts)
    if HAND_EMPTY not in facts or here == START:
        return None
    if here in symbols.containers:
        if ("opened", here) not in facts:
            return None
        resting = "inside"
    else:
        resting = "on_top"
    found = [f[1] for f in facts if f[0] == resting and f[2] == here and symbols.object_category[f[1]] == argument]
    if not found:
        return None
    obj = min(found)
    return (facts - {(resting, obj, here), HAND_EMPTY}) | {("holding", obj)}


def _place(facts: frozenset[Fact], argument: str, symbols: SceneSymbols) -> frozenset[Fact] | None:
    held, here = held_object(facts), robot_location(facts)
    if held is None or argument != here or here not in symbols.receptacles:
        return None
    if here in symbols.containers:
        if ("opened", here) not in facts:
            return None
        put: Fact = ("inside", held, here)
    else:
        put = ("on_top", held, here)
    return (facts - {("holding", held)}) | {put, HAND_EMPTY}


def _door(before: str, after: str) -> Transition:
    def run(facts: frozenset[Fact], argument: str, symbols: SceneSymbols) -> frozenset[Fact] | None:
        if argument not in symbols.containers or robot_location(facts) != argument or (before, argument) not in facts:
            return None
        return (facts - {(before, argument)}) | {(after, argument)}
    return run


FAST: dict[str, Transition] = {
    "nav": _nav, "pick": _pick, "place": _place, "open": _door("closed", "opened"), "close": _door("opened", "closed"),
}
