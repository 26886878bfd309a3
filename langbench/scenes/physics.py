"""Settle placed objects in pybullet (DIRECT) and report which ones moved or fell."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import ctypes
from collections.abc import Iterator
from contextlib import contextmanager
import os
import sys

import numpy as np


@contextmanager
def _c_stdout_silenced() -> Iterator[None]:
    """pybullet prints its build date on the C stdout when it connects; keep it out of --json output."""
    sys.stdout.flush()
    saved = os.dup(1)
    with open(os.devnull, "wb") as devnull:
        os.dup2(devnull.fileno(), 1)
        try:
            yield
        finally:
            ctypes.CDLL(None).fflush(None)
            os.dup2(saved, 1)
            os.close(saved)


with _c_stdout_silenced():
    import pybullet


from langbench.scenes.house import House
from langbench.scenes.geometry import category_mesh
from langbench.world import Catalogue

SETTLE_SECONDS = 0.5
TIME_STEP = 1.0 / 240.0
MOVE_TOLERANCE = 0.03  # metres an object may shift while settling
SLAB = 0.04  # thickness of the static slab under each support region


@dataclass(frozen=True, slots=True)
class BodySpec:
    category: str
    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]


class PhysicsWorld:
    """One pybullet DIRECT client reused across episodes; reset for each settle."""

    def __init__(self) -> None:
        with _c_stdout_silenced():
            self.client = pybullet.connect(pybullet.DIRECT)
        self._shape_cache: dict[str, int] = {}

    def close(self) -> None:
        pybullet.disconnect(self.client)

    def _shape(self, catalogue: Catalogue, category: str) -> int:
        if category not in self._shape_cache:
            spec = catalogue.categories[category]
            sx, sy, sz = spec.size
            if spec.shape == "sphere":
                shape = pybullet.createCollisionShape(pybullet.GEOM_SPHERE, radius=min(sx, sy, sz) / 2, physicsClientId=self.client)
            elif spec.shape == "cylinder":
                shape = pybullet.createCollisionShape(pybullet.GEOM_CYLINDER, radius=min(sx, sy) / 2, height=sz, physicsClientId=self.client)
            else:
                vertices = np.asarray(category_mesh(spec).vertices)
                shape = pybullet.createCollisionShape(pybullet.GEOM_MESH, vertices=vertices.tolist(), physicsClientId=self.client)
            self._shape_cache[category] = shape
        return self._shape_cache[category]

    def settle(self, house: House, catalogue: Catalogue, bodies: Sequence[BodySpec]) -> list[tuple[tuple[float, float, float], tuple[float, float, float, float], float]]:
        """Simulate the bodies at rest on the house's support regions; per body: (position, orientation, drift)."""
        client = self.client
        pybullet.resetSimulation(physicsClientId=client)
        self._shape_cache.clear()
        pybullet.setGravity(0, 0, -9.81, physicsClientId=client)
        pybullet.setTimeStep(TIME_STEP, physicsClientId=client)
        for placement in house.receptacles.values():
            region = placement.region
            slab = pybullet.createCollisionShape(
                pybullet.GEOM_BOX, halfExtents=(region.half_x + 0.02, region.half_y + 0.02, SLAB / 2), physicsClientId=client
            )
            pybullet.createMultiBody(
                0, slab, basePosition=(placement.x, placement.y, region.z - SLAB / 2),
                baseOrientation=pybullet.getQuaternionFromEuler((0, 0, placement.yaw)), physicsClientId=client,
            )
        ids = []
        for body in bodies:
            spec = catalogue.categories[body.category]
            mass = max(0.05, float(np.prod(spec.size)) * 400.0)
            ids.append(pybullet.createMultiBody(
                mass, self._shape(catalogue, body.category), basePosition=body.position,
                baseOrientation=body.orientation, physicsClientId=client,
            ))
        for _ in range(int(SETTLE_SECONDS / TIME_STEP)):
            pybullet.stepSimulation(physicsClientId=client)
        results = []
        for body, body_id in zip(bodies, ids):
            position, orientation = pybullet.getBasePositionAndOrientation(body_id, physicsClientId=client)
            drift = float(np.linalg.norm(np.subtract(position, body.position)))
            results.append((tuple(round(v, 4) + 0.0 for v in position), tuple(round(v, 5) + 0.0 for v in orientation), drift))
        return results
