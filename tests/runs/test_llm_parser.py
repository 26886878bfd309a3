"""The language-model answer parser: every accepted form, no crash on anything, agreement with the prompt."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from langbench.env.actions import action_space_names
from langbench.runs.llm.parser import SkillParser
from langbench.runs.llm.prompt import Prompt
from langbench.episodes import Episode
from langbench.errors import LangbenchError
from langbench.world import load_catalogue

CATALOGUE = load_catalogue()
PARSER = SkillParser(CATALOGUE, action_space_names(CATALOGUE))
PLAN = ("nav(black_table)", "pick(apple)", "nav(fridge)", "open(fridge)", "place(fridge)", "close(fridge)", "STOP")


@pytest.mark.parametrize("answer", [
    "nav(black_table)\npick(apple)\nnav(fridge)\nopen(fridge)\nplace(fridge)\nclose(fridge)\nSTOP",
    'navigate("black table"), pick("apple"), navigate("fridge"), open_fridge(), place_on_recep("fridge"), close_fridge(), STOP.',
    "```python\nplan = [navigate('Black Table'), pick('an apple'), navigate('the fridge'), open('fridge'), place('fridge'), close('fridge'), STOP]\n```",
    "1. navigate(black_table)  # the apple should be there\n2. pick(apple)\n3. navigate(fridge) // walk over\n4. open_fridge()\n"
    "5. place_on_recep(fridge)\n6. close_fridge()\n7. STOP",
    "Sure! Here is my plan:\n- nav(black-table)\n- pick_up(apple)\n- go_to(fridge)\n- open_cabinet(\"fridge\")\n- put(fridge)\n- close_cabinet(fridge)\n- stop()\nnav(sofa)",
])
def test_every_accepted_form_reads_as_the_same_plan(answer: str) -> None:
    parsed = PARSER.parse(answer)
    assert parsed.skills == PLAN and not parsed.format_error


def test_the_papers_drawer_form_and_display_names_with_spaces() -> None:
    parsed = PARSER.parse('navigate("left drawer"), open_cabinet("left drawer"), pick("Rubik\'s cube"), navigate("TV stand"), place_on_recep("TV stand")')
    assert parsed.skills == ("nav(left_drawer)", "open(left_drawer)", "pick(rubiks_cube)", "nav(tv_stand)", "place(tv_stand)")


@pytest.mark.parametrize("answer", ["", "I would first look around the kitchen.", "navigate(garage), pick(unicorn)", "open(sofa)", None])
def test_an_answer_without_a_known_skill_is_a_format_error(answer: str) -> None:
    parsed = PARSER.parse(answer)  # type: ignore[arg-type]
    assert parsed.format_error and parsed.skills == ()


def test_unknown_calls_are_kept_aside() -> None:
    parsed = PARSER.parse("navigate(garage), navigate(sofa)")
    assert parsed.skills == ("nav(sofa)",) and parsed.unknown == ("navigate(garage)",)


@settings(max_examples=300, deadline=None)
@given(st.text(alphabet=st.sampled_from(list("()[]\"'#/_ -.,\n") + list("navigatepickSTOPlcofrdg0123")), max_size=120))
def test_the_parser_never_raises(text: str) -> None:
    parsed = PARSER.parse(text)
    assert all(skill in PARSER.actions for skill in parsed.skills)


def test_every_skill_the_prompt_teaches_maps_to_an_action(env_episodes: list[Episode]) -> None:
    """For each name the rendered prompt lists, every skill form it teaches parses to an action of the space."""
    episode = env_episodes[0]
    system = Prompt.load(None).messages(episode, CATALOGUE)[0]["content"]
    receptacles = re.search(r"^Receptacles: (.*)\.$", system, re.MULTILINE).group(1).split(", ")  # type: ignore[union-attr]
    containers = re.search(r"containers \((.*?)\)", system).group(1).split(", ")  # type: ignore[union-attr]
    objects = re.search(r"^Objects that may be in the house: (.*)\.$", system, re.MULTILINE).group(1).split(", ")  # type: ignore[union-attr]
    assert len(receptacles) == len(episode.receptacles) and len(objects) == len(CATALOGUE.categories)
    taught = [f"navigate({r})" for r in receptacles] + [f"place({r})" for r in receptacles] + [f"pick({o})" for o in objects]
    taught += [f"{verb}({c})" for c in containers for verb in ("open", "close")] + ["STOP"]
    for skill in taught:
        assert len(PARSER.parse(skill).skills) == 1, skill
    examples = system.split("Example 1")[1]
    assert PARSER.parse(examples).skills[-1] == "STOP" and not PARSER.parse(examples).unknown


def test_a_users_prompt_is_checked(tmp_path: Path) -> None:
    good = tmp_path / "good.txt"
    good.write_text("Use these: $actions in a house with $receptacles. It costs $$0.")
    prompt = Prompt.load(good)
    assert prompt.digest != Prompt.load(None).digest
    bad = tmp_path / "bad.txt"
    bad.write_text("Hello $goal")
    with pytest.raises(LangbenchError, match=r"unknown placeholder \$goal"):
        Prompt.load(bad)
