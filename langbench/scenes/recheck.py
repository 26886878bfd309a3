"""Settle stored object poses fully in pybullet and say which object left its pose: validate --physics.

Generation places objects at rest and simulates only scenes where objects may touch; this is the
proof that nothing but the time changed. Every object of a scene is simulated for FULL_SETTLE_STEPS
(half a second, five times generation's settle), all dynamic, and a scene passes only when no object
fell, moved more than REST_DRIFT or tilted more than REST_TILT.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from langbench.scenes.geometry import meshes_digest
from langbench.scenes.house import HOUSE_SETS, House, house_set
from langbench.scenes.physics import TIME_STEP, BodySpec, PhysicsWorld, Settled
from langbench.scenes.settling import FALL_DEPTH
from langbench.world import Catalogue

FULL_SETTLE_STEPS = round(0.5 / TIME_STEP)
REST_DRIFT = 0.005  # metres an object at rest may move when simulated again
REST_TILT = 2.0  # degrees it may tilt

# object id, category, receptacle, position, quaternion (x, y, z, w)
StoredPose = tuple[str, str, str, tuple[float, float, float], tuple[float, float, float, float]]


def rest_problem(object_ids: Sequence[str], results: Sequence[Settled]) -> str | None:
    """What the first object that did not stay at rest did, or None when every one stayed."""
    for object_id, result in zip(object_ids, results):
        if result.drop > FALL_DEPTH:
            return f"{object_id} fell {result.drop:.3f} m"
        if result.tilt > REST_TILT:
            return f"{object_id} tilted {result.tilt:.1f} degrees (tolerance {REST_TILT:g})"
        if result.drift > REST_DRIFT:
            return f"{object_id} moved {result.drift * 1000:.1f} mm (tolerance {REST_DRIFT * 1000:g} mm)"
    return None


class PoseRecheck:
    """One physics client and every known house by id, reused across the episodes of a validation run.

    `mesh_dir` holds the real meshes a split was generated with; without it objects are primitives.
    """

    def __init__(self, catalogue: Catalogue, mesh_dir: Path | None = None) -> None:
        self.catalogue = catalogue
        self.houses: dict[str, House] = {
            house.house_id: house for name in HOUSE_SETS for house in house_set(name, catalogue)
        }
        self.world = PhysicsWorld(mesh_dir)
        self.meshes_digest = meshes_digest(mesh_dir)

    def problem(self, house_id: str, poses: Sequence[StoredPose]) -> str | None:
        """None when every object stays at rest when settled fully again; else what the first one that did not did."""
        house = self.houses.get(house_id)
        if house is None:
            return f"house {house_id!r} is not a langbench house, cannot simulate it"
        bodies = [BodySpec(category, receptacle, tuple(position), tuple(orientation))
                  for _, category, receptacle, position, orientation in poses]
        results = self.world.settle(house, self.catalogue, bodies, FULL_SETTLE_STEPS)
        return rest_problem([object_id for object_id, *_ in poses], results)

    def close(self) -> None:
        self.world.close()
