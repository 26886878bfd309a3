"""Which receptacle stands immediately left and right of which, from the receptacles' poses alone.

One function serves grounding (spatial phrases, through `scenes.receptacle_neighbours`) and the
environment (what the robot sees beside the receptacle it stands at), so an instruction's
"left of the sink" and the feedback's "to its left" can never disagree. A receptacle's yaw is the
direction of its local x axis, which is the viewer's left as seen facing it; receptacles with the
same yaw back onto the same wall, and their order along it is the projection of their centres on
the left-to-right direction (-cos yaw, -sin yaw).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

Neighbours = dict[str, tuple[str | None, str | None]]
QUARTER = math.pi / 2


def wall_neighbours(poses: Mapping[str, tuple[float, float, float]]) -> Neighbours:
    """(left, right) for each receptacle given `name -> (x, y, yaw)`; None at the end of a wall run.

    Neighbours never wrap round a corner. Receptacles sharing one position (a layout without
    geometry, e.g. an imported episode) have no neighbours: there is no order to read.
    """
    walls: dict[int, list[tuple[float, str]]] = {}
    for name, (x, y, yaw) in poses.items():
        wall = round(yaw / QUARTER) % 4
        walls.setdefault(wall, []).append((-math.cos(yaw) * x - math.sin(yaw) * y, name))
    result: Neighbours = {}
    for run in walls.values():
        run.sort()
        for i, (offset, name) in enumerate(run):
            left = run[i - 1] if i > 0 else None
            right = run[i + 1] if i + 1 < len(run) else None
            result[name] = (
                left[1] if left is not None and not math.isclose(left[0], offset, abs_tol=1e-6) else None,
                right[1] if right is not None and not math.isclose(right[0], offset, abs_tol=1e-6) else None,
            )
    return {name: result[name] for name in poses}
