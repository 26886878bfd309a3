"""Re-settle stored object poses in pybullet and say which object fell, tipped or moved: validate --physics.

The thresholds are the ones placement rejects candidates with, so a stored scene passes exactly
when it would have been accepted had it been sampled at these poses.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from langbench.scenes.geometry import meshes_digest
from langbench.scenes.house import HOUSE_SETS, House, house_set
from langbench.scenes.physics import BodySpec, PhysicsWorld
from langbench.scenes.placement import FALL_DEPTH, MOVE_TOLERANCE, REST_SPEED, TILT_TOLERANCE
from langbench.world import Catalogue

# object id, category, receptacle, position, quaternion (x, y, z, w)
StoredPose = tuple[str, str, str, tuple[float, float, float], tuple[float, float, float, float]]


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
        """None when every object stays put when simulated again; else what the first unstable object did."""
        house = self.houses.get(house_id)
        if house is None:
            return f"house {house_id!r} is not a langbench house, cannot simulate it"
        bodies = [BodySpec(category, receptacle, tuple(position), tuple(orientation))
                  for _, category, receptacle, position, orientation in poses]
        for (object_id, *_), result in zip(poses, self.world.settle(house, self.catalogue, bodies)):
            if result.drop > FALL_DEPTH:
                return f"{object_id} fell {result.drop:.3f} m"
            if result.tilt > TILT_TOLERANCE:
                return f"{object_id} tilted {result.tilt:.0f} degrees"
            if result.drift > MOVE_TOLERANCE or result.speed > REST_SPEED:
                return f"{object_id} drifts {result.drift:.3f} m (tolerance {MOVE_TOLERANCE} m), at {result.speed:.2f} m/s"
        return None

    def close(self) -> None:
        self.world.close()
