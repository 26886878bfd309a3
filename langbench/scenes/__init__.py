"""Houses, object geometry, placement sampling and pybullet settling: the only users of trimesh and pybullet."""

from langbench.scenes.furniture import SupportRegion
from langbench.scenes.house import HOUSE_SETS, House, ReceptaclePlacement, Wall, house_library, house_set, receptacle_neighbours
from langbench.scenes.settling import PlacedObject, PlacedScene, sample_scene

__all__ = [
    "House", "PlacedObject", "PlacedScene", "ReceptaclePlacement", "SupportRegion", "Wall",
    "HOUSE_SETS", "house_library", "house_set", "receptacle_neighbours", "sample_scene",
]
