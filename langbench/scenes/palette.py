"""The one palette of the scene: the colours every picture of a house uses (the agent's camera, `render`).

Objects take their catalogue colour; a container is white goods, other receptacles wood unless
named here. Kept apart from both pictures so that the plan a user renders and the view an agent
sees cannot drift apart in colour.
"""

from __future__ import annotations

Colour = tuple[float, float, float]

OBJECT_COLOURS: dict[str, Colour] = {
    "black": (0.1, 0.1, 0.1), "blue": (0.15, 0.3, 0.85), "brown": (0.45, 0.3, 0.15), "green": (0.2, 0.65, 0.25),
    "grey": (0.5, 0.5, 0.5), "orange": (1.0, 0.55, 0.1), "pink": (1.0, 0.6, 0.7), "purple": (0.5, 0.2, 0.6),
    "red": (0.85, 0.1, 0.1), "silver": (0.75, 0.75, 0.8), "white": (0.95, 0.95, 0.95), "yellow": (0.95, 0.85, 0.15),
    "multicoloured": (0.9, 0.4, 0.8),
}
UNKNOWN: Colour = (0.5, 0.5, 0.5)
# Furniture keeps clear of the object colours it holds: no white shelves under white plates, no steel basin under knives.
FURNITURE: dict[str, Colour] = {
    "black_table": (0.22, 0.22, 0.24), "brown_table": (0.5, 0.33, 0.18), "sofa": (0.35, 0.4, 0.6), "sink": (0.4, 0.45, 0.52),
    "left_drawer": (0.58, 0.44, 0.3), "right_drawer": (0.58, 0.44, 0.3),
}
WOOD: Colour = (0.75, 0.65, 0.5)
WHITE_GOODS: Colour = (0.6, 0.68, 0.74)
DOOR: Colour = (0.5, 0.56, 0.62)
FLOOR: Colour = (0.62, 0.58, 0.52)


def object_colour(colour: str) -> Colour:
    """An object's colour from its catalogue colour name (grey when the name is unknown)."""
    return OBJECT_COLOURS.get(colour, UNKNOWN)


def receptacle_colour(name: str, is_container: bool) -> Colour:
    """A receptacle's colour: its own for named furniture, else white goods for a container and wood otherwise."""
    return FURNITURE.get(name, WHITE_GOODS if is_container else WOOD)
