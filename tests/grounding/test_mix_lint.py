"""A split's mix and its families: a task type the mix leaves out is a lint error, and `templates count` counts what the mix draws."""

from __future__ import annotations

import json
from pathlib import Path

from click.testing import CliRunner

from langbench.cli import cli
from langbench.episodes.splits import SplitSpec, packaged_splits
from langbench.grounding.lint import lint_library
from langbench.grounding.space import library_counts
from langbench.templates import load_library
from langbench.world import load_catalogue
from tests.grounding.test_lint import good, library


def two_families(tmp_path: Path) -> Path:
    """A train family of type move_to (a.yaml) and one of type go_to (b.yaml, its type on line 24)."""
    return library(tmp_path, {"a.yaml": good(family="mover"), "b.yaml": good(family="goer").replace("type: move_to", "type: go_to")})


def split(mix: dict[str, float] | None, datasets: tuple[str, ...] = ("train",)) -> dict[str, SplitSpec]:
    return {"odd": SplitSpec(name="odd", datasets=datasets, mix=mix)}


def test_a_family_whose_type_the_mix_leaves_out_is_reported_at_its_type(tmp_path: Path) -> None:
    found = [str(f) for f in lint_library(two_families(tmp_path), splits=split({"move_to": 1}))]
    assert found == [f"{tmp_path / 'b.yaml'}:24: split odd's mix does not list task type 'go_to', so family 'goer' would get "
                     "no episodes there: give the type a weight (0 leaves it out on purpose)"]


def test_a_type_at_0_no_mix_or_a_split_not_drawing_on_the_family_is_clean(tmp_path: Path) -> None:
    directory = two_families(tmp_path)
    assert lint_library(directory, splits=split({"move_to": 1, "go_to": 0})) == []
    assert lint_library(directory, splits=split(None)) == []
    assert lint_library(directory, splits=split({"move_to": 1}, datasets=("rephrasing",))) == []


def test_count_counts_only_the_families_a_split_gives_episodes(tmp_path: Path) -> None:
    templates = load_library(two_families(tmp_path)).templates
    catalogue = load_catalogue()
    for mix, families in (({"move_to": 1, "go_to": 0}, 1), ({"move_to": 1}, 1), ({"move_to": 1, "go_to": 2}, 2), (None, 2)):
        assert library_counts(templates, catalogue, split(mix))["by_split"] == {"odd": {"families": families, "phrasings": 11 * families}}


def test_the_packaged_novel_objects_counts_its_two_pick_and_place_types_only() -> None:
    result = CliRunner().invoke(cli, ["templates", "count", "--json"], catch_exceptions=False)
    counts = json.loads(result.output)["by_split"]
    spec = packaged_splits()["novel_objects"]
    weighed = [t for t in load_library().templates if t.dataset in spec.datasets and (spec.weights or {}).get(t.type, 0) > 0]
    assert {t.type for t in weighed} == {"move_from_to", "move_to"}
    assert counts["novel_objects"] == {"families": len(weighed), "phrasings": sum(len(t.phrasings) for t in weighed)}
    assert counts["novel_objects"]["families"] < counts["train"]["families"]  # the same families, fewer of them drawn
