"""The catalogue: 33 categories in a type hierarchy, 11 receptacles, words spelled right."""

from __future__ import annotations

from pathlib import Path

import pytest

from langbench.errors import CatalogueError
from langbench.world import indefinite, load_catalogue, plural
from langbench.world.catalogue import PICKABLE, ReceptacleKind


def test_catalogue_matches_the_benchmark() -> None:
    catalogue = load_catalogue()
    assert len(catalogue.categories) == 33
    assert set(catalogue.heldout_categories) == {"mug", "orange", "lid", "toy_airplane", "wrench"}
    assert len(catalogue.receptacles) == 11
    containers = {n for n, r in catalogue.receptacles.items() if r.kind is ReceptacleKind.CONTAINER}
    assert containers == {"fridge", "left_drawer", "right_drawer"}
    assert all(not catalogue.receptacles[c].default_open for c in containers)
    assert catalogue.supertypes["apple"] == ("apple", "fruit", PICKABLE)
    assert set(catalogue.categories_of("fruit")) >= {"apple", "orange", "banana"}


def test_every_use_names_one_category() -> None:
    catalogue = load_catalogue()
    uses = [use for category in catalogue.categories.values() for use in category.uses]
    assert len(uses) == len(set(uses))


@pytest.mark.parametrize(
    "noun, expected", [("apple", "an apple"), ("lemon", "a lemon"), ("orange", "an orange"), ("padlock", "a padlock")]
)
def test_indefinite_article_by_sound(noun: str, expected: str) -> None:
    assert indefinite(noun) == expected


def test_article_override_wins() -> None:
    assert indefinite("hour", "an") == "an hour"
    assert indefinite("unicorn", "a") == "a unicorn"


@pytest.mark.parametrize(
    "noun, expected", [("cup", "cups"), ("box", "boxes"), ("strawberry", "strawberries"), ("toy airplane", "toy airplanes")]
)
def test_plurals(noun: str, expected: str) -> None:
    assert plural(noun) == expected


def test_catalogue_plural_overrides() -> None:
    assert load_catalogue().categories["knife"].plural_noun == "knives"


def test_bad_catalogue_names_file_and_field(tmp_path: Path) -> None:
    path = tmp_path / "catalogue.yaml"
    path.write_text("groups: {fruit: x}\ncategories:\n  apple: {group: fruit, size: [1, 1], shape: cube}\nreceptacles: {}\n")
    with pytest.raises(CatalogueError) as error:
        load_catalogue(path)
    assert str(path) in str(error.value) and "apple" in str(error.value)
