"""The predicates of the domain and the kind of entity each argument names: the one table.

Templates' goals are linted against it (grounding/lint.py), the PDDL model declares its fluents
from it (pddl/model.py). The kinds follow the skills (domain/table.py): an object rests on top
of a surface or inside a container, never the other way, and the robot stands at a location,
which is a receptacle or its start pose.
"""

from __future__ import annotations

from langbench.world.catalogue import PICKABLE, ReceptacleKind

LOCATION = "location"  # a receptacle or the start pose: where the robot can stand
SURFACE = ReceptacleKind.SURFACE.value
CONTAINER = ReceptacleKind.CONTAINER.value

# predicate -> (parameter name, parameter kind), in argument order
PREDICATES: dict[str, tuple[tuple[str, str], ...]] = {
    "on_top": (("o", PICKABLE), ("s", SURFACE)),
    "inside": (("o", PICKABLE), ("c", CONTAINER)),
    "holding": (("o", PICKABLE),),
    "hand_empty": (),
    "robot_at": (("l", LOCATION),),
    "opened": (("c", CONTAINER),),
    "closed": (("c", CONTAINER),),
}


def argument_kinds(predicate: str) -> tuple[str, ...] | None:
    """The kinds of `predicate`'s arguments in order, None when the domain has no such predicate."""
    signature = PREDICATES.get(predicate)
    return None if signature is None else tuple(kind for _, kind in signature)
