"""The release's names for objects and receptacles mapped to the langbench catalogue's names.

Objects are YCB and ReplicaCAD asset configs ("016_pear.object_config.json", instances
"016_pear_:0000"); receptacles are ReplicaCAD support surfaces ("receptacle_aabb_sink_kitchen_counter")
or the push points of articulated furniture ("fridge_push_point"). The two tables were checked
against the release's own instructions (for example "black table" names Tbl1).
"""

from __future__ import annotations

import re

from langbench.errors import LangbenchError

# Asset name without its numeric prefix -> category.
ASSET_CATEGORY: dict[str, str] = {
    "tuna_fish_can": "can", "pudding_box": "box", "banana": "banana", "strawberry": "strawberry",
    "apple": "apple", "lemon": "lemon", "peach": "peach", "pear": "pear", "orange": "orange", "plum": "plum",
    "bleach_cleanser": "cleanser", "mug": "mug", "sponge": "sponge", "skillet_lid": "lid", "plate": "plate",
    "spoon": "spoon", "knife": "knife", "spatula": "spatula", "power_drill": "drill", "scissors": "scissors",
    "padlock": "padlock", "adjustable_wrench": "wrench", "phillips_screwdriver": "screwdriver",
    "hammer": "hammer", "extra_large_clamp": "clamp", "tennis_ball": "ball", "cups": "cup",
    "colored_wood_blocks": "block", "toy_airplane": "toy_airplane", "lego_duplo": "lego",
    "rubiks_cube": "rubiks_cube", "frl_apartment_book": "book", "frl_apartment_bowl": "bowl",
}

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

_CONFIG = re.compile(r"^(?:\d{3}(?:-[a-z])?_)?(?P<asset>.+?)(?:_\d{2})?\.object_config\.json$")


def config_category(config: str) -> str | None:
    """'016_pear.object_config.json' -> 'pear'; None for an asset the catalogue has no category for."""
    match = _CONFIG.match(config)
    return ASSET_CATEGORY.get(match.group("asset")) if match else None


def type_name(release_type: str) -> str:
    """A category as the release spells it in goals ('toy airplane', 'rubriks cube') -> the catalogue's name."""
    name = release_type.strip().replace(" ", "_")
    return TYPE_ALIASES.get(name, name)


class ReleaseFormatError(LangbenchError):
    """A release file whose contents do not follow the episode format the importer knows."""


def receptacle(name: str) -> str | None:
    """The langbench receptacle a release surface or push point names; None for one we do not model."""
    return RECEPTACLE.get(name)
