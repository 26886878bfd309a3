"""Settle placed objects in pybullet (DIRECT) and measure how far each moved, tipped or fell.

Each settle starts from an empty world (resetSimulation), so the outcome depends only on the
episode, never on the episodes simulated before it in the same process: a shard's bytes do not
depend on which worker built it. Only receptacles that hold an object are built, packed into a few
static compounds of boxes; objects are rigid bodies (maximal coordinates, created in one batched
call per category) with their exact box or their convex hull. Creation and stepping are the cost;
bench/scenes.py measures both.
"""

from __future__ import annotations

import ctypes
import math
import os
import sys
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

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

from langbench.scenes.furniture import Part
from langbench.scenes.geometry import CollisionKind, ShapeLibrary
from langbench.scenes.house import House, ReceptaclePlacement
from langbench.world import Catalogue

TIME_STEP = 1.0 / 240.0
SETTLE_STEPS = 24  # 0.1 s: anything unsupported has dropped, tipped or gathered speed by then
SOLVER_ITERATIONS = 10
DENSITY = 400.0  # kg / m^3 of an object's bounding box; only ratios matter for resting contact
COMPOUND_LIMIT = 16  # pybullet keeps at most 16 children of a collision shape array
DROP = 0.0005  # metres above its support an object starts, so it never starts in contact


@dataclass(frozen=True, slots=True)
class BodySpec:
    """An object to simulate: its category, the receptacle it rests on or in, its start pose (world, quaternion x, y, z, w)."""

    category: str
    receptacle: str
    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]


@dataclass(frozen=True, slots=True)
class Settled:
    """Where a body came to rest and how much it changed: metres moved, degrees tilted, final speed."""

    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]
    drift: float
    drop: float
    tilt: float
    speed: float


def _quaternion(yaw: float) -> tuple[float, float, float, float]:
    return (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


def _tilt_degrees(start: Sequence[float], end: Sequence[float]) -> float:
    """Angle between the body's up axis before and after, from the two quaternions."""
    def up(q: Sequence[float]) -> np.ndarray:
        x, y, z, w = q
        return np.array([2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y)])

    cosine = float(np.clip(np.dot(up(start), up(end)), -1.0, 1.0))
    return math.degrees(math.acos(cosine))


class PhysicsWorld:
    """One pybullet DIRECT client reused across episodes; the world is rebuilt for each settle."""

    def __init__(self, mesh_dir: Path | None = None) -> None:
        with _c_stdout_silenced():
            self.client = pybullet.connect(pybullet.DIRECT)
        self.mesh_dir = mesh_dir
        self._libraries: dict[int, ShapeLibrary] = {}

    def close(self) -> None:
        pybullet.disconnect(self.client)

    def shapes(self, catalogue: Catalogue) -> ShapeLibrary:
        """The object shapes physics uses for this catalogue (real meshes when the world has a mesh directory)."""
        key = id(catalogue)
        if key not in self._libraries:
            self._libraries[key] = ShapeLibrary(catalogue, self.mesh_dir)
        return self._libraries[key]

    def _receptacles(self, placements: Sequence[ReceptaclePlacement]) -> None:
        """The receptacles as a few static compounds of boxes (one body is much cheaper to create than many)."""
        parts: list[tuple[Part, ReceptaclePlacement]] = [(part, p) for p in placements for part in p.design.parts]
        for start in range(0, len(parts), COMPOUND_LIMIT):
            chunk = parts[start:start + COMPOUND_LIMIT]
            shape = pybullet.createCollisionShapeArray(
                [pybullet.GEOM_BOX] * len(chunk), halfExtents=[part.half for part, _ in chunk],
                collisionFramePositions=[(*p.to_world(part.centre[0], part.centre[1]), part.centre[2]) for part, p in chunk],
                collisionFrameOrientations=[_quaternion(p.yaw) for _, p in chunk], physicsClientId=self.client,
            )
            pybullet.createMultiBody(0, shape, useMaximalCoordinates=True, physicsClientId=self.client)

    def _object_shape(self, library: ShapeLibrary, category: str) -> int:
        shape = library.shape(category)
        if shape.collision is CollisionKind.BOX:
            return pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=shape.half, physicsClientId=self.client)
        return pybullet.createCollisionShape(pybullet.GEOM_MESH, vertices=shape.hull_vertices, physicsClientId=self.client)

    def settle(self, house: House, catalogue: Catalogue, bodies: Sequence[BodySpec], steps: int = SETTLE_STEPS) -> list[Settled]:
        """Simulate the bodies resting on their receptacles for `steps` steps; one Settled per body, in order."""
        client = self.client
        pybullet.resetSimulation(physicsClientId=client)
        pybullet.setGravity(0, 0, -9.81, physicsClientId=client)
        pybullet.setPhysicsEngineParameter(fixedTimeStep=TIME_STEP, numSolverIterations=SOLVER_ITERATIONS,
                                           deterministicOverlappingPairs=1, physicsClientId=client)
        self._receptacles([house.receptacles[name] for name in sorted({body.receptacle for body in bodies})])
        library = self.shapes(catalogue)
        ids: list[int] = [0] * len(bodies)
        for category in sorted({body.category for body in bodies}):
            members = [i for i, body in enumerate(bodies) if body.category == category]
            half = library.shape(category).half
            mass = max(0.05, 8 * half[0] * half[1] * half[2] * DENSITY)
            # one batched call per category, then each body turned to its own pose
            created = pybullet.createMultiBody(mass, self._object_shape(library, category),
                                               batchPositions=[bodies[i].position for i in members], useMaximalCoordinates=True,
                                               physicsClientId=client)
            for i, body_id in zip(members, [created] if isinstance(created, int) else created):
                pybullet.resetBasePositionAndOrientation(body_id, bodies[i].position, bodies[i].orientation, physicsClientId=client)
                ids[i] = body_id
        for _ in range(steps):
            pybullet.stepSimulation(physicsClientId=client)
        results = []
        for body, body_id in zip(bodies, ids):
            position, orientation = pybullet.getBasePositionAndOrientation(body_id, physicsClientId=client)
            velocity, _ = pybullet.getBaseVelocity(body_id, physicsClientId=client)
            results.append(Settled(
                position=tuple(round(v, 4) + 0.0 for v in position),  # type: ignore[arg-type]
                orientation=tuple(round(v, 6) + 0.0 for v in orientation),  # type: ignore[arg-type]
                drift=float(np.linalg.norm(np.subtract(position, body.position))),
                drop=float(body.position[2] - position[2]),
                tilt=_tilt_degrees(body.orientation, orientation),
                speed=float(np.linalg.norm(velocity)),
            ))
        return results
