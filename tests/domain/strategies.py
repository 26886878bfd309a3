"""Hypothesis strategies for the domain tests: small scenes in a consistent state, and skills over them (absent names too)."""

from __future__ import annotations

from hypothesis import strategies as st

from langbench.domain import HAND_EMPTY, START, SceneSymbols
from langbench.logic import Fact

CATEGORIES = ("apple", "cup", "ball")


@st.composite
def scenes(draw: st.DrawFn) -> tuple[frozenset[Fact], SceneSymbols]:
    """A scene and a consistent state of it: every object rests somewhere or is the one held."""
    surfaces = [f"table_{i}" for i in range(draw(st.integers(1, 3)))]
    containers = [f"fridge_{i}" for i in range(draw(st.integers(0, 2)))]
    receptacles = tuple(draw(st.permutations(surfaces + containers)))
    categories = draw(st.lists(st.sampled_from(CATEGORIES), max_size=5))
    objects = {f"{category}_{i}": category for i, category in enumerate(categories)}
    held = draw(st.sampled_from([None, *objects]))
    facts: set[Fact] = {("robot_at", draw(st.sampled_from([START, *receptacles])))}
    facts.add(HAND_EMPTY if held is None else ("holding", held))
    for container in containers:
        facts.add(("opened" if draw(st.booleans()) else "closed", container))
    for obj in objects:
        if obj != held:
            where = draw(st.sampled_from(receptacles))
            facts.add(("inside" if where in containers else "on_top", obj, where))
    return frozenset(facts), SceneSymbols(objects, frozenset(containers), receptacles)


def skills(symbols: SceneSymbols) -> st.SearchStrategy[str]:
    places = [*symbols.receptacles, "ghost"]
    return st.one_of(
        st.builds("nav({})".format, st.sampled_from(places)),
        st.builds("pick({})".format, st.sampled_from([*CATEGORIES, "lego"])),
        st.builds("place({})".format, st.sampled_from(places)),
        st.builds("open({})".format, st.sampled_from(places)),
        st.builds("close({})".format, st.sampled_from(places)),
    )
