"""Lint reports each kind of mistake with the file and line where it is, through the CLI too."""

from __future__ import annotations

from pathlib import Path

import pytest
from click.testing import CliRunner

from langbench.cli import cli
from langbench.episodes.splits import SplitSpec
from langbench.grounding.lint import lint_library

GOOD = """\
templates:
  - family: good
    dataset: {dataset}
    placeholders:
      object: {{type: pickable_object}}
      target: {{type: surface}}
      source: {{type: surface, hidden: true}}
    distinct: [[source, target]]
    starts:
      - {{object: object, at: source}}
    goal: "(exists (?x - {{object}}) (on_top ?x {{target}}))"
    phrasings:
{phrasings}
    type: move_to
"""


def library(tmp_path: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    return tmp_path


def good(dataset: str = "train", phrasings: list[str] | None = None, family: str = "good") -> str:
    phrasings = phrasings or [f'"Put {{object:a}} on the {{target}} now {i}."' for i in range(11)]
    text = GOOD.format(dataset=dataset, phrasings="\n".join(f"      - {p}" for p in phrasings))
    return text.replace("family: good", f"family: {family}")


def findings_of(directory: Path) -> list[str]:
    return [str(f) for f in lint_library(directory)]


def test_a_good_library_is_clean(tmp_path: Path) -> None:
    assert findings_of(library(tmp_path, {"a.yaml": good()})) == []


def test_a_heldout_placeholder_is_filled_from_the_heldout_categories(tmp_path: Path) -> None:
    text = good(dataset="rephrasing").replace("object: {type: pickable_object}", "object: {type: pickable_object, heldout: true}")
    assert "heldout: true" in text
    assert findings_of(library(tmp_path, {"a.yaml": text})) == []


def test_unknown_placeholder_is_reported_at_its_line(tmp_path: Path) -> None:
    text = good().replace('"Put {object:a} on the {target} now 3."', '"Put {object:a} on the {targte} now 3."')
    found = findings_of(library(tmp_path, {"a.yaml": text}))
    assert len(found) == 1
    assert found[0].startswith(f"{tmp_path / 'a.yaml'}:16: templates.0.phrasings.3: ") and "'targte'" in found[0]


def test_placeholder_missing_from_a_phrasing(tmp_path: Path) -> None:
    text = good().replace('"Put {object:a} on the {target} now 5."', '"Put {object:a} somewhere 5."')
    found = findings_of(library(tmp_path, {"a.yaml": text}))
    assert len(found) == 1 and "leaves out placeholder 'target'" in found[0]


def test_every_bad_entry_of_every_file_is_reported(tmp_path: Path) -> None:
    bad = good().replace("{target} now 0", "{nope} now 0")
    second = good(family="other").replace("{target} now 1", "{nada} now 1")
    both = bad + second.split("templates:\n", 1)[1]
    found = findings_of(library(tmp_path, {"a.yaml": both, "b.yaml": "templates: [}\n"}))
    assert len(found) == 3
    assert found[2].startswith(f"{tmp_path / 'b.yaml'}:1: YAML")


def test_phrasing_shared_between_train_and_evaluation(tmp_path: Path) -> None:
    shared = '"Put {object:a} on the {target} now 4."'
    files = {"a.yaml": good(), "b.yaml": good("rephrasing", [shared.replace("object", "thing").replace("thing", "object")], "ev")}
    found = findings_of(library(tmp_path, files))
    assert len(found) == 1 and "shared between train and evaluation" in found[0]
    assert found[0].startswith(f"{tmp_path / 'b.yaml'}:13:")


def test_unsatisfiable_constraints(tmp_path: Path) -> None:
    text = good().replace("target: {type: surface}", "target: {type: container, exclude: [fridge, left_drawer, right_drawer]}")
    found = findings_of(library(tmp_path, {"a.yaml": text}))
    assert any(":6: placeholder 'target': no entity can fill it (unsatisfiable)" in f for f in found)
    text = good().replace("target: {type: surface}", "target: {type: surface, exclude: [chair, black_table, brown_table, tv_stand, sink, left_counter, right_counter]}")
    text = text.replace("source: {type: surface, hidden: true}", "source: {type: surface, hidden: true, exclude: [chair, black_table, brown_table, tv_stand, sink, left_counter, right_counter]}")
    found = findings_of(library(tmp_path, {"a.yaml": text}))
    assert any("no binding keeps every distinct pair apart (unsatisfiable)" in f for f in found)


def test_unknown_type_and_goal_argument_of_the_wrong_kind(tmp_path: Path) -> None:
    text = good().replace("object: {type: pickable_object}", "object: {type: gadget}").replace("(on_top ?x {target})", "(and (on_top ?x {target}) (inside ?x sofa))")
    found = findings_of(library(tmp_path, {"a.yaml": text}))
    assert any(":5: placeholder 'object': unknown type 'gadget'" in f for f in found)
    assert any(":11: inside: 'sofa' is a surface, expected a container" in f for f in found)


@pytest.mark.parametrize("phrasing, message", [
    ('"Put an {object} on the {target}."', "not a literal article"),
    ('"Put all the {object} on the {target}."', "needs {name:plural}"),
    ('"Put every {object:plural} on the {target}."', "take the singular"),
    ('"Put the {object:a} on the {target}."', "doubles the article"),
])
def test_grammar_mistakes_are_caught(tmp_path: Path, phrasing: str, message: str) -> None:
    phrasings = [phrasing] + [f'"Put {{object:a}} on the {{target}} now {i}."' for i in range(10)]
    found = findings_of(library(tmp_path, {"a.yaml": good("multiple_objects", phrasings=phrasings)}))  # train would also say 'for all'
    assert len(found) == 1 and message in found[0] and ":13:" in found[0]


def test_held_out_categories_never_fill_a_train_placeholder(tmp_path: Path) -> None:
    text = good().replace("object: {type: pickable_object}", "object: {type: orange}")
    found = findings_of(library(tmp_path, {"a.yaml": text}))
    assert any("would bind a held-out category" in f for f in found)
    heldout_split = lint_library(library(tmp_path, {"a.yaml": good()}), splits={"train": SplitSpec(name="train", datasets=("train",), categories="all")})
    assert [f.where for f in heldout_split] == ["split train"]


def test_too_few_train_phrasings(tmp_path: Path) -> None:
    found = findings_of(library(tmp_path, {"a.yaml": good(phrasings=['"Put {object:a} on the {target}."'])}))
    assert len(found) == 1 and "needs 11" in found[0]


def test_cli_lint_exits_1_and_prints_findings(tmp_path: Path) -> None:
    library(tmp_path, {"a.yaml": good().replace("{target} now 2", "{tgt} now 2")})
    result = CliRunner().invoke(cli, ["templates", "lint", "--dir", str(tmp_path)], catch_exceptions=False)
    assert result.exit_code == 1
    assert result.output.splitlines()[0].startswith(f"{tmp_path / 'a.yaml'}:15: ")
    assert result.output.splitlines()[-1] == "1 problems"


def test_cli_count_on_a_broken_library_is_one_line_exit_2(tmp_path: Path) -> None:
    library(tmp_path, {"a.yaml": good().replace("{target} now 2", "{tgt} now 2")})
    result = CliRunner().invoke(cli, ["templates", "count", "--dir", str(tmp_path)], catch_exceptions=False)
    assert result.exit_code == 2
    assert len(result.output.strip().splitlines()) == 1 and "a.yaml:15" in result.output


def test_a_family_without_a_task_type_is_reported_at_its_entry(tmp_path: Path) -> None:
    found = findings_of(library(tmp_path, {"a.yaml": good().replace("    type: move_to\n", "")}))
    assert len(found) == 1 and found[0].startswith(f"{tmp_path / 'a.yaml'}:2: templates.0.type: ") and "required" in found[0].lower()
    heldout_split = lint_library(library(tmp_path, {"a.yaml": good()}), splits={"novel": SplitSpec(name="novel", datasets=("train",), categories="heldout")})
    assert heldout_split == []  # Novel Objects: the train phrasings with held-out objects only


def test_a_train_family_that_quantifies_over_all_instances_is_reported(tmp_path: Path) -> None:
    text = good().replace('"Put {object:a} on the {target} now 2."', '"Put every {object} on the {target} now 2."')
    text = text.replace("      - {object: object, at: source}", "      - {object: object, at: source, count: [1, 2]}")
    text = text.replace('goal: "(exists (?x - {object}) (on_top ?x {target}))"', 'goal: "(forall (?x - {object}) (on_top ?x {target}))"')
    found = findings_of(library(tmp_path, {"a.yaml": text}))
    assert len(found) == 3
    assert any("forall" in f for f in found) and any("every instance" in f for f in found) and any("one instance" in f for f in found)
    assert findings_of(library(tmp_path, {"a.yaml": good("multiple_objects", family="ev").replace("(exists", "(forall")})) == []


def test_goal_predicates_are_the_domains_table(tmp_path: Path) -> None:
    """hand_empty is a predicate; on_top takes a surface, as the skills and the PDDL model say; robot_at a receptacle."""
    fine = good().replace('goal: "(exists (?x - {object}) (on_top ?x {target}))"',
                          'goal: "(and (exists (?x - {object}) (on_top ?x {target})) (hand_empty) (robot_at {target}))"')
    (tmp_path / "fine").mkdir()
    (tmp_path / "wrong").mkdir()
    assert findings_of(library(tmp_path / "fine", {"a.yaml": fine})) == []
    wrong = good().replace("target: {type: surface}", "target: {type: container}")
    found = findings_of(library(tmp_path / "wrong", {"a.yaml": wrong}))
    assert any("on_top: '{target}' is a container, expected a surface" in f for f in found), found


def test_a_destination_that_can_read_as_where_the_object_lies_is_reported(tmp_path: Path) -> None:
    two_way = ['"Gather every {object} you can find on the {target}."', '"Take {object:a} that you see in the {target}."',
               '"Fetch the {object} lying on the {target}."']
    one_way = ['"Gather every {object} you can find, and set them all on the {target}."', '"Put the {object} on the {target}."',
               '"Find the {object} and place it on the {target}."', '"Bring every {object} in the house to the {target}."']
    text = good(dataset="multiple_objects", phrasings=two_way + one_way)
    found = [f for f in findings_of(library(tmp_path, {"a.yaml": text})) if "can attach" in f]
    lines = [line for line, row in enumerate(text.splitlines(), start=1) if any(p in row for p in two_way)]
    assert [f.split(":")[1] for f in found] == [str(line) for line in lines], found
    assert all("{target} can attach to {object}" in f for f in found)


def test_the_packaged_library_reads_one_way() -> None:
    assert [str(f) for f in lint_library() if "can attach" in str(f)] == []
