"""The release's names for objects and receptacles mapped to the langbench catalogue's names.

Objects are YCB and ReplicaCAD asset configs ("016_pear.object_config.json", instances
"016_pear_:0000"), each of a category by the release's own object sets (data/llarp_object_sets.yaml,
copied from the release's dataset.yaml); receptacles are ReplicaCAD support surfaces ("receptacle_aabb_sink_kitchen_counter")
or the push points of articulated furniture ("fridge_push_point"). The receptacle table was checked
against the release's own instructions (for example "black table" names Tbl1).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import yaml

from langbench.errors import LangbenchError
from langbench.resources import data_file

OBJECT_SETS = "llarp_object_sets.yaml"
CONFIG_SUFFIX = ".object_config.json"

# Support surfaces and push points -> receptacle.
RECEPTACLE: dict[str, str] = {
    "receptacle_aabb_Chr1_Top1_frl_apartment_chair_01": "chair",
    "receptacle_aabb_Tbl1_Top1_frl_apartment_table_01": "black_table",
    "receptacle_aabb_Tbl2_Top1_frl_apartment_table_02": "brown_table",
    "receptacle_aabb_TvStnd1_Top1_frl_apartment_tvstand": "tv_stand",
    "receptacle_aabb_sink_kitchen_counter": "sink",
    "receptacle_aabb_counter_left_kitchen_counter": "left_counter",
    "receptacle_aabb_counter_right_kitchen_counter": "right_counter",
    "receptacle_aabb_Sofa_frl_apartment_sofa": "sofa",
    "receptacle_aabb_middle_topfrl_apartment_refrigerator": "fridge",
    "fridge_push_point": "fridge",
    "receptacle_aabb_drawer_left_top_frl_apartment_kitchen_counter": "left_drawer",
    "receptacle_aabb_drawer_right_top_frl_apartment_kitchen_counter": "right_drawer",
}

# Spellings the release's goals and entity lists use for category names.
TYPE_ALIASES: dict[str, str] = {"rubriks_cube": "rubiks_cube"}

@dataclass(frozen=True)
class ObjectSets:
    """The release's category of every asset it uses, and its held-out categories, in catalogue names."""

    asset_category: dict[str, str]  # asset config stem ('016_pear') -> category ('pear')
    heldout: tuple[str, ...]


@functools.cache
def object_sets() -> ObjectSets:
    """The release's object sets, read once from the packaged data/llarp_object_sets.yaml."""
    raw = yaml.safe_load(data_file(OBJECT_SETS).read_text())
    assets = {stem: type_name(category) for category, stems in raw["categories"].items() for stem in stems}
    return ObjectSets(assets, tuple(type_name(category) for category in raw["heldout"]))


def asset_stem(config: str) -> str:
    """'016_pear.object_config.json' -> '016_pear'."""
    return config.removesuffix(CONFIG_SUFFIX)


def config_category(config: str) -> str | None:
    """'016_pear.object_config.json' -> 'pear'; None for an asset the release's object sets do not list."""
    return object_sets().asset_category.get(asset_stem(config))


def type_name(release_type: str) -> str:
    """A category as the release spells it in goals ('toy airplane', 'rubriks cube') -> the catalogue's name."""
    name = release_type.strip().replace(" ", "_")
    return TYPE_ALIASES.get(name, name)


class ReleaseFormatError(LangbenchError):
    """A release file whose contents do not follow the episode format the importer knows."""


def receptacle(name: str) -> str | None:
    """The langbench receptacle a release surface or push point names; None for one we do not model."""
    return RECEPTACLE.get(name)
