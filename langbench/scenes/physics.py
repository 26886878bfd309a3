"""Settle placed objects in pybullet (DIRECT) and measure how far each moved, tipped or fell.

Each world starts empty (resetSimulation) and holds up to SCENES_PER_WORLD scenes at once, each in
its own collision group: the scenes share pybullet calls (each costs about 0.1 ms whatever it
creates) but never touch, and a scene settles to exactly the same floats alone or beside others
(a test checks this). So the outcome depends only on the scene itself, never on what was simulated
before or beside it, and a shard's bytes do not depend on which worker built it. Only receptacles
that hold an object are built, one static body each from a shape per furniture design; objects are
rigid bodies (maximal coordinates, created in one batched call per category) with their exact box
or their convex hull; a body that is not dynamic is static, for the others to rest against. Creation
and stepping are the cost; bench/scenes.py measures both. Generation calls this only for scenes whose
objects may touch (scenes/placement.py); validate --physics calls it for every scene (scenes/recheck.py).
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



@contextmanager
def _c_stdout_silenced(streams: tuple[int, ...] = (1,)) -> Iterator[None]:
    """Send the C-level output of pybullet (its build date, printed at import) to /dev/null.

    Python's streams are flushed first and C's stdio after, so nothing of ours is lost or reordered.
    """
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(fd) for fd in streams]
    with open(os.devnull, "wb") as devnull:
        for fd in streams:
            os.dup2(devnull.fileno(), fd)
        try:
            yield
        finally:
            ctypes.CDLL(None).fflush(None)
            for fd, copy in zip(streams, saved):
                os.dup2(copy, fd)
                os.close(copy)


with _c_stdout_silenced((1, 2)):  # "pybullet build time: ..." is neither the command's output nor an error
    import pybullet

from langbench.scenes.furniture import Design
from langbench.scenes.geometry import CollisionKind, ShapeLibrary, yaw_quaternion
from langbench.scenes.house import House, ReceptaclePlacement
from langbench.world import Catalogue

TIME_STEP = 1.0 / 240.0  # at 1/120 s small hulls rock by up to 5 degrees while settling; at 1/240 s under half a degree
SETTLE_STEPS = 24  # 0.1 s: anything unsupported has dropped, tipped or gathered speed by then
SOLVER_ITERATIONS = 10
DENSITY = 400.0  # kg / m^3 of an object's bounding box; only ratios matter for resting contact
SCENES_PER_WORLD = 8  # more share calls better, but overlapping scenes slow the broadphase (bench/generate.py)


@dataclass(frozen=True, slots=True)
class BodySpec:
    """An object to simulate: its category, the receptacle it rests on or in, its start pose (world, quaternion x, y, z, w);
    a body that is not `dynamic` stays where it is (static), for others to rest against."""

    category: str
    receptacle: str
    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]
    dynamic: bool = True


@dataclass(frozen=True, slots=True)
class Settled:
    """Where a body came to rest and how much it changed: metres moved, degrees tilted, final speed."""

    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]
    drift: float
    drop: float
    tilt: float
    speed: float


def _up(q: Sequence[float]) -> tuple[float, float, float]:
    """The world's up direction in the body's own frame (the rotation's third row), whatever the body's yaw."""
    x, y, z, w = q
    return 2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)


def _tilt_degrees(start: Sequence[float], end: Sequence[float]) -> float:
    """How far the body turned away from level, from the two quaternions: the angle between the world's up
    direction seen from the body before and after (a body lying on its side that rolls counts too)."""
    cosine = sum(a * b for a, b in zip(_up(start), _up(end)))
    return math.degrees(math.acos(min(1.0, max(-1.0, cosine))))


def _design_key(design: Design) -> tuple[tuple[tuple[float, float, float], tuple[float, float, float]], ...]:
    """A furniture design as sortable numbers: designs are built in this order in every world."""
    return tuple((part.centre, part.half) for part in design.parts)


class PhysicsWorld:
    """One pybullet DIRECT client reused across episodes; the world is rebuilt for each group of scenes settled."""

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

    def _bodies(self, mass: float, shape: int, poses: Sequence[tuple[Sequence[float], Sequence[float]]]) -> list[int]:
        """Bodies of one shape at these (position, quaternion) poses, created in one call."""
        client = self.client
        created = pybullet.createMultiBody(mass, shape, batchPositions=[position for position, _ in poses],
                                           useMaximalCoordinates=True, physicsClientId=client)
        ids = [created] if isinstance(created, int) else list(created)
        for body_id, (position, orientation) in zip(ids, poses):
            pybullet.resetBasePositionAndOrientation(body_id, position, orientation, physicsClientId=client)
        return ids

    def _object_shape(self, library: ShapeLibrary, category: str) -> int:
        shape = library.shape(category)
        if shape.collision is CollisionKind.BOX:
            return pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=shape.half, physicsClientId=self.client)
        return pybullet.createCollisionShape(pybullet.GEOM_MESH, vertices=shape.hull_vertices, physicsClientId=self.client)

    def settle(self, house: House, catalogue: Catalogue, bodies: Sequence[BodySpec], steps: int = SETTLE_STEPS) -> list[Settled]:
        """Simulate the bodies resting on their receptacles for `steps` steps; one Settled per body, in order."""
        return self.settle_many(catalogue, [(house, bodies)], steps)[0]

    def settle_many(self, catalogue: Catalogue, scenes: Sequence[tuple[House, Sequence[BodySpec]]],
                    steps: int = SETTLE_STEPS) -> list[list[Settled]]:
        """settle() for many scenes, SCENES_PER_WORLD at a time side by side; the same results as one by one."""
        results: list[list[Settled]] = []
        for start in range(0, len(scenes), SCENES_PER_WORLD):
            results += self._settle_together(catalogue, scenes[start:start + SCENES_PER_WORLD], steps)
        return results

    def _settle_together(self, catalogue: Catalogue, scenes: Sequence[tuple[House, Sequence[BodySpec]]], steps: int) -> list[list[Settled]]:
        client = self.client
        pybullet.resetSimulation(physicsClientId=client)
        pybullet.setGravity(0, 0, -9.81, physicsClientId=client)
        pybullet.setPhysicsEngineParameter(fixedTimeStep=TIME_STEP, numSolverIterations=SOLVER_ITERATIONS,
                                           deterministicOverlappingPairs=1, physicsClientId=client)
        # Creation order decides contact order, so within a scene it must not depend on the other scenes:
        # receptacles by design then name, objects by category then position in the scene.
        receptacles = self._receptacles(scenes)
        ids, objects = self._objects(catalogue, scenes)
        for body_id, slot in receptacles + objects:  # each scene collides only with itself
            pybullet.setCollisionFilterGroupMask(body_id, -1, 1 << slot, 1 << slot, physicsClientId=client)
        for _ in range(steps):
            pybullet.stepSimulation(physicsClientId=client)
        return [[self._settled(body, body_id) for body, body_id in zip(bodies, ids[slot])] for slot, (_, bodies) in enumerate(scenes)]

    def _receptacles(self, scenes: Sequence[tuple[House, Sequence[BodySpec]]]) -> list[tuple[int, int]]:
        """A static body for each receptacle that holds an object, one shape and one call per design: (body id, slot)."""
        users: dict[tuple, list[tuple[int, ReceptaclePlacement]]] = {}
        for slot, (house, bodies) in enumerate(scenes):
            for name in sorted({body.receptacle for body in bodies}):
                placement = house.receptacles[name]
                users.setdefault(_design_key(placement.design), []).append((slot, placement))
        created: list[tuple[int, int]] = []
        for key in sorted(users):
            parts = users[key][0][1].design.parts
            shape = pybullet.createCollisionShapeArray(
                [pybullet.GEOM_BOX] * len(parts), halfExtents=[part.half for part in parts],
                collisionFramePositions=[part.centre for part in parts], physicsClientId=self.client,
            )
            poses = [((p.x, p.y, 0.0), yaw_quaternion(p.yaw)) for _, p in users[key]]
            created += zip(self._bodies(0, shape, poses), (slot for slot, _ in users[key]))
        return created

    def _objects(self, catalogue: Catalogue, scenes: Sequence[tuple[House, Sequence[BodySpec]]]) -> tuple[list[list[int]], list[tuple[int, int]]]:
        """The objects, one call per category (and static or not): the body id of each per scene, and every (body id, slot) made."""
        library = self.shapes(catalogue)
        ids: list[list[int]] = [[0] * len(bodies) for _, bodies in scenes]
        by_category: dict[tuple[str, bool], list[tuple[int, int]]] = {}
        for slot, (_, bodies) in enumerate(scenes):
            for i, body in enumerate(bodies):
                by_category.setdefault((body.category, body.dynamic), []).append((slot, i))
        created: list[tuple[int, int]] = []
        for (category, dynamic), members in sorted(by_category.items()):
            half = library.shape(category).half
            mass = max(0.05, 8 * half[0] * half[1] * half[2] * DENSITY) if dynamic else 0.0
            poses = [(scenes[slot][1][i].position, scenes[slot][1][i].orientation) for slot, i in members]
            for (slot, i), body_id in zip(members, self._bodies(mass, self._object_shape(library, category), poses)):
                ids[slot][i] = body_id
                created.append((body_id, slot))
        return ids, created

    def _settled(self, body: BodySpec, body_id: int) -> Settled:
        position, orientation = pybullet.getBasePositionAndOrientation(body_id, physicsClientId=self.client)
        velocity, _ = pybullet.getBaseVelocity(body_id, physicsClientId=self.client)
        return Settled(
            position=tuple(round(v, 4) + 0.0 for v in position),  # type: ignore[arg-type]
            orientation=tuple(round(v, 6) + 0.0 for v in orientation),  # type: ignore[arg-type]
            drift=math.dist(position, body.position),
            drop=float(body.position[2] - position[2]),
            tilt=_tilt_degrees(body.orientation, orientation),
            speed=math.hypot(*velocity),
        )
