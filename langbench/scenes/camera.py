"""The one camera of a house: pybullet's TinyRenderer view of what the robot sees where it stands.

The environment's RGB observation (128x128) and `langbench render --view ego` (320x240) are both
this camera, in the palette of scenes/palette.py, so a rendered picture is what the agent sees.

Receptacles are coloured boxes (containers a hollow shell with a door while closed), objects the
catalogue primitives in their catalogue colour. Objects keep their settled pose until the agent
moves them; a placed object goes to the next free slot of its receptacle, a held one out of view.
Where objects rest is read off the episode's settled poses, so any furniture model fits.
The camera stands in front of the robot's receptacle looking at it; at the start it overlooks the room
from above its middle. A container's door is drawn open only while the robot stands at that container:
from anywhere else every door looks shut, so the image never tells an open container from afar.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence, Set
from typing import Protocol

import numpy as np

from langbench.scenes.geometry import ShapeLibrary
from langbench.scenes.palette import DOOR, FLOOR, WHITE_GOODS, object_colour, receptacle_colour
from langbench.scenes.physics import _c_stdout_silenced, pybullet
from langbench.world import Catalogue

_HIDDEN = (0.0, 0.0, -10.0)
WALL = 0.03  # thickness of container panels


class ReceptacleLike(Protocol):
    name: str
    kind: str
    position: tuple[float, float, float]
    yaw: float
    size: tuple[float, float, float]
    opened: bool


class ObjectLike(Protocol):
    id: str
    category: str
    position: tuple[float, float, float]
    receptacle: str
    orientation: tuple[float, float, float, float]


def _quaternion(yaw: float) -> tuple[float, float, float, float]:
    return (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


class HouseCamera:
    """One pybullet DIRECT client holding visual-only bodies of the current episode's house.

    `size` is a square side or (width, height); `shapes`, when given, draws each object as its
    mesh (real meshes, `--meshes`) instead of its catalogue primitive.
    """

    def __init__(self, catalogue: Catalogue, size: int | tuple[int, int] = 128, shapes: ShapeLibrary | None = None) -> None:
        self.catalogue = catalogue
        self.width, self.height = (size, size) if isinstance(size, int) else size
        self.shapes = shapes
        with _c_stdout_silenced():
            self.client = pybullet.connect(pybullet.DIRECT)
        self._bodies: dict[str, int] = {}
        self._where: dict[str, str | None] = {}
        self._category: dict[str, str] = {}
        self._doors: dict[str, int] = {}
        self._door_pose: dict[str, tuple[tuple[float, float, float], tuple[float, float, float, float]]] = {}
        self._opened: set[str] = set()
        self._receptacles: dict[str, ReceptacleLike] = {}
        self._slots: dict[str, int] = {}
        self._rest: dict[str, float] = {}
        self._projection = pybullet.computeProjectionMatrixFOV(70.0, self.width / self.height, 0.05, 20.0)

    def close(self) -> None:
        pybullet.disconnect(self.client)

    def _box(self, half: tuple[float, float, float], rgb: tuple[float, float, float], position: tuple[float, float, float], yaw: float) -> int:
        shape = pybullet.createVisualShape(pybullet.GEOM_BOX, halfExtents=half, rgbaColor=(*rgb, 1.0), physicsClientId=self.client)
        return pybullet.createMultiBody(0, -1, shape, basePosition=position, baseOrientation=_quaternion(yaw), physicsClientId=self.client)

    def _local(self, receptacle: ReceptacleLike, x: float, y: float, z: float) -> tuple[float, float, float]:
        cos, sin = math.cos(receptacle.yaw), math.sin(receptacle.yaw)
        px, py, _ = receptacle.position
        return (px + cos * x - sin * y, py + sin * x + cos * y, z)

    def load(self, receptacles: Sequence[ReceptacleLike], objects: Sequence[ObjectLike]) -> None:
        """Rebuild the scene for a new episode."""
        client = self.client
        pybullet.resetSimulation(physicsClientId=client)
        self._bodies.clear(), self._where.clear(), self._category.clear(), self._doors.clear(), self._door_pose.clear(), self._slots.clear(), self._rest.clear()
        self._receptacles = {r.name: r for r in receptacles}
        self._opened = {r.name for r in receptacles if r.opened}
        for obj in objects:
            bottom = obj.position[2] - self.catalogue.categories[obj.category].size[2] / 2
            self._rest[obj.receptacle] = min(bottom, self._rest.get(obj.receptacle, bottom))
        for r in receptacles:
            self._rest.setdefault(r.name, r.size[2] * (0.5 if r.kind == "container" else 1.0))
        self._box((8.0, 8.0, 0.01), FLOOR, (3.5, 3.0, -0.01), 0.0)
        for r in receptacles:
            sx, sy, sz = r.size
            if r.kind != "container":
                self._box((sx / 2, sy / 2, sz / 2), receptacle_colour(r.name, False), self._local(r, 0, 0, sz / 2), r.yaw)
                continue
            shelf = min(self._rest[r.name], sz - 2 * WALL)
            for half, centre in (
                ((sx / 2, WALL, sz / 2), (0.0, -sy / 2 + WALL, sz / 2)),
                ((WALL, sy / 2, sz / 2), (-sx / 2 + WALL, 0.0, sz / 2)),
                ((WALL, sy / 2, sz / 2), (sx / 2 - WALL, 0.0, sz / 2)),
                ((sx / 2, sy / 2, WALL), (0.0, 0.0, sz - WALL)),
                ((sx / 2, sy / 2, WALL), (0.0, 0.0, shelf - WALL)),
            ):
                self._box(half, WHITE_GOODS, self._local(r, *centre), r.yaw)
            pose = (self._local(r, 0.0, sy / 2 - WALL, sz / 2), _quaternion(r.yaw))
            self._door_pose[r.name] = pose
            self._doors[r.name] = self._box((sx / 2, WALL, sz / 2), DOOR, pose[0], r.yaw)
            if r.name in self._opened:
                self._move(self._doors[r.name], _HIDDEN, (0.0, 0.0, 0.0, 1.0))
        for obj in objects:
            self._bodies[obj.id] = self._object(obj)
            self._where[obj.id] = obj.receptacle
            self._category[obj.id] = obj.category

    def _object(self, obj: ObjectLike) -> int:
        spec = self.catalogue.categories[obj.category]
        rgba = (*object_colour(spec.colour), 1.0)
        sx, sy, sz = spec.size
        if self.shapes is not None:
            mesh = self.shapes.shape(obj.category).mesh
            shape = pybullet.createVisualShape(pybullet.GEOM_MESH, vertices=mesh.vertices.tolist(), indices=mesh.faces.reshape(-1).tolist(),
                                               rgbaColor=rgba, physicsClientId=self.client)
        elif spec.shape == "sphere":
            shape = pybullet.createVisualShape(pybullet.GEOM_SPHERE, radius=min(spec.size) / 2, rgbaColor=rgba, physicsClientId=self.client)
        elif spec.shape == "cylinder":
            shape = pybullet.createVisualShape(pybullet.GEOM_CYLINDER, radius=min(sx, sy) / 2, length=sz, rgbaColor=rgba, physicsClientId=self.client)
        else:
            shape = pybullet.createVisualShape(pybullet.GEOM_BOX, halfExtents=(sx / 2, sy / 2, sz / 2), rgbaColor=rgba, physicsClientId=self.client)
        return pybullet.createMultiBody(0, -1, shape, basePosition=obj.position, baseOrientation=obj.orientation, physicsClientId=self.client)

    def _move(self, body: int, position: tuple[float, float, float], orientation: tuple[float, float, float, float]) -> None:
        pybullet.resetBasePositionAndOrientation(body, position, orientation, physicsClientId=self.client)

    def _slot(self, category: str, receptacle: str) -> tuple[float, float, float]:
        """Where an object the agent placed rests: slots in a 4 x 2 grid over the support region, then stacked."""
        r = self._receptacles[receptacle]
        k = self._slots.get(receptacle, 0)
        self._slots[receptacle] = k + 1
        column, row, layer = k % 4, (k // 4) % 2, k // 8
        half_x, half_y = r.size[0] / 2 - 0.1, r.size[1] / 2 - 0.1
        half_z = self.catalogue.categories[category].size[2] / 2
        return self._local(r, (column - 1.5) * half_x / 2, (row - 0.5) * half_y, self._rest[receptacle] + half_z + 0.1 * layer)

    def render(self, location: str, where: Mapping[str, str | None], opened: Set[str]) -> np.ndarray:
        """The view from `location` after moving bodies to `where` (object -> receptacle, None when held).

        Of `opened`, only the container at `location` shows open (see the module docstring).
        """
        opened = opened & {location}
        for obj, receptacle in where.items():
            if self._where.get(obj) == receptacle:
                continue
            self._where[obj] = receptacle
            position = _HIDDEN if receptacle is None else self._slot(self._category[obj], receptacle)
            self._move(self._bodies[obj], position, (0.0, 0.0, 0.0, 1.0))
        for name, door in self._doors.items():
            if name in opened and name not in self._opened:
                self._move(door, _HIDDEN, (0.0, 0.0, 0.0, 1.0))
            elif name not in opened and name in self._opened:
                self._move(door, *self._door_pose[name])
        self._opened = set(opened)
        view = pybullet.computeViewMatrix(*self._viewpoint(location), (0.0, 0.0, 1.0))
        _, _, rgba, _, _ = pybullet.getCameraImage(
            self.width, self.height, view, self._projection, renderer=pybullet.ER_TINY_RENDERER,
            shadow=0, flags=pybullet.ER_NO_SEGMENTATION_MASK, physicsClientId=self.client
        )
        return np.asarray(rgba, dtype=np.uint8).reshape(self.height, self.width, 4)[:, :, :3].copy()

    def _viewpoint(self, location: str) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        receptacle = self._receptacles.get(location)
        if receptacle is None:  # at the start: overlook the room from above its middle
            xs = [r.position[0] for r in self._receptacles.values()]
            ys = [r.position[1] for r in self._receptacles.values()]
            cx, cy = (min(xs) + max(xs)) / 2, (min(ys) + max(ys)) / 2
            return (cx, cy - 1.5, 2.6), (cx, cy, 0.5)
        sy = receptacle.size[1]
        look = self._rest[location]
        return self._local(receptacle, 0.0, sy / 2 + 0.8, look + 0.7), self._local(receptacle, 0.0, 0.0, look)
