"""The catalogue as typed objects: categories, the type hierarchy, receptacles, the held-out set."""

from langbench.world.catalogue import Catalogue, Category, Receptacle, ReceptacleKind, load_catalogue
from langbench.world.words import indefinite, plural

__all__ = ["Catalogue", "Category", "Receptacle", "ReceptacleKind", "indefinite", "load_catalogue", "plural"]
