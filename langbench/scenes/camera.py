"""The one camera of a house: pybullet's TinyRenderer views of what the robot sees where it stands.

The environment's RGB observation (`rgb_size`, 336 px by default), env.views() and `langbench render
--view ego` are all this camera, in the palette of scenes/palette.py, so a rendered picture is what
the agent sees. Where it stands the camera takes the overview (`frame`, the RGB observation), then
close-ups of the objects the overview draws too small (`frames`; which views: scenes/views.py).

Furniture is drawn as built (scenes/furniture.py: the sink's basin, the fridge's shelves, the
drawer's tray, legs, backrests); objects are their category models (scenes/models.py), in their
settled poses until the agent moves them. A placed object goes to a free spot of its receptacle's
support, a held one out of view. At a receptacle the camera frames it and every object on or in it
(scenes/framing.py): the objects come out large, nothing the symbolic view lists is left out. At
the start it overlooks the room from above. A container's door is drawn open only while the robot
stands at that container, so the image never tells an open container from afar; open, its front
panels are left out and the camera looks in under its roof. Closed, the camera frames its front from
the container's geometry alone: the shot, and so the picture, is the same whatever it holds (issue 34:
framing the objects inside put the camera behind the shut door, or filled the frame with the door's
colour, and either told that something was inside). Diffuse light, no shadows.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence, Set
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import trimesh

from langbench.domain import START
from langbench.scenes.framing import BASIN_PITCH, CONTAINER_PITCH, FIELD_OF_VIEW, STEEP_PITCH, SURFACE_PITCH, TURN, Shot, box_corners, frame, view_axes
from langbench.scenes.furniture import Design, Part, SupportRegion, design
from langbench.scenes.geometry import ShapeLibrary, quaternion_matrix, yaw_quaternion
from langbench.scenes.models import visual_model
from langbench.scenes.palette import DOOR, FLOOR, object_colour, receptacle_colour
from langbench.scenes.physics import _c_stdout_silenced, pybullet
from langbench.scenes.views import Boxes, Direction, Target, close_up_label, close_ups, heading, hull_area, silhouette_area
from langbench.world import Catalogue

DEFAULT_SIZE = 336  # the frame side the vision-language protocol sends; learned policies may ask for 128
_HIDDEN = (0.0, 0.0, -10.0)
_UPRIGHT = (0.0, 0.0, 0.0, 1.0)
SPACING = 0.02  # metres kept free around an object the agent places
_SAMPLE_GRID = np.array([(a, b, c) for a in (-1, 0, 1) for b in (-1, 0, 1) for c in (-1, 0, 1)], dtype=np.float64)
LIGHT = {"lightAmbientCoeff": 0.65, "lightDiffuseCoeff": 0.45, "lightSpecularCoeff": 0.02}
Pose = tuple[tuple[float, float, float], tuple[float, float, float, float]]
Arrangement = tuple[tuple[str, str | None, Pose], ...]  # (object, receptacle or None when held, pose), in load order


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


@dataclass(frozen=True, slots=True)
class View:
    """One view the camera takes where the robot stands: its shot, and what it shows in words."""

    shot: Shot
    label: str  # "the whole sofa", "close-up of the fridge's top shelf, left": never the objects' names


@dataclass(frozen=True, slots=True)
class Frame:
    """One rendered view: the picture, what it shows in words and, when asked for, which object each pixel shows."""

    rgb: np.ndarray  # height x width x 3, uint8
    objects: tuple[str, ...] = ()  # object ids, indexed by `labels`
    labels: np.ndarray | None = None  # height x width: index into `objects`, -1 where no object is drawn (segment=True)
    label: str = ""  # the view's label

    def pixels(self) -> dict[str, int]:
        """Object id -> how many pixels it covers (objects drawn nowhere are left out)."""
        if self.labels is None:
            return {}
        counts = np.bincount(self.labels[self.labels >= 0].ravel(), minlength=len(self.objects))
        return {obj: int(n) for obj, n in zip(self.objects, counts) if n}

    def mask(self, obj: str) -> np.ndarray:
        """Where `obj` is drawn (height x width booleans)."""
        assert self.labels is not None, "render with segment=True"
        return self.labels == self.objects.index(obj)


def _front_panel(part: Part, door: Part) -> bool:
    """A part lying in the door's plane (a drawer's front wall): left out while the container is open."""
    front, back = door.centre[1] + door.half[1], door.centre[1] - door.half[1]
    return part.centre[1] - part.half[1] >= back - 0.05 and part.centre[1] + part.half[1] <= front + 1e-9


class HouseCamera:
    """One pybullet DIRECT client holding visual-only bodies of the current episode's house.

    `size` is a square side or (width, height); `shapes`, when given, draws a category that has a
    real mesh file (`--meshes`) as that mesh in its catalogue colour instead of its model.
    """

    def __init__(self, catalogue: Catalogue, size: int | tuple[int, int] = DEFAULT_SIZE, shapes: ShapeLibrary | None = None) -> None:
        self.catalogue = catalogue
        self.width, self.height = (size, size) if isinstance(size, int) else size
        self.shapes = shapes
        with _c_stdout_silenced():
            self.client = pybullet.connect(pybullet.DIRECT)
        self._visual: dict[tuple[str, int], int] = {}  # (category, part) -> visual shape, shared by an episode's objects of that category
        self._bodies: dict[str, list[int]] = {}
        self._owner: dict[int, str] = {}  # body -> object id
        self._where: dict[str, str | None] = {}
        self._pose: dict[str, tuple[tuple[float, float, float], tuple[float, float, float, float]]] = {}
        self._category: dict[str, str] = {}
        self._doors: dict[str, list[int]] = {}  # container -> the bodies drawn only while it is closed
        self._opened: set[str] = set()
        self._receptacles: dict[str, ReceptacleLike] = {}
        self._designs: dict[str, Design] = {}
        self._models: dict[str, tuple[np.ndarray, np.ndarray]] = {}  # category -> its drawn triangles and their normals, object frame
        self._hulls: dict[str, np.ndarray] = {}  # category -> the vertices of its drawn model's convex hull, object frame
        self._areas: dict[tuple[str, str, tuple, Direction], tuple[float, float]] = {}  # (object, location, pose, direction) -> its silhouette and hull areas along that axis
        self._planned: tuple[tuple, tuple[View, ...]] | None = None  # the last views planned, by what they were planned from
        self._projection = pybullet.computeProjectionMatrixFOV(FIELD_OF_VIEW, self.width / self.height, 0.05, 20.0)

    def close(self) -> None:
        pybullet.disconnect(self.client)

    def _local(self, receptacle: ReceptacleLike, x: float, y: float, z: float) -> tuple[float, float, float]:
        cos, sin = math.cos(receptacle.yaw), math.sin(receptacle.yaw)
        px, py, pz = receptacle.position
        return (px + cos * x - sin * y, py + sin * x + cos * y, pz + z)

    def _box(self, half: tuple[float, float, float], rgb: tuple[float, float, float], position: tuple[float, float, float], yaw: float) -> int:
        shape = pybullet.createVisualShape(pybullet.GEOM_BOX, halfExtents=half, rgbaColor=(*rgb, 1.0), physicsClientId=self.client)
        return pybullet.createMultiBody(0, -1, shape, basePosition=position, baseOrientation=yaw_quaternion(yaw), physicsClientId=self.client)

    def _part(self, r: ReceptacleLike, part: Part, rgb: tuple[float, float, float]) -> int:
        return self._box(part.half, rgb, self._local(r, *part.centre), r.yaw)

    def load(self, receptacles: Sequence[ReceptacleLike], objects: Sequence[ObjectLike]) -> None:
        """Rebuild the scene for a new episode."""
        pybullet.resetSimulation(physicsClientId=self.client)
        for table in (self._visual, self._bodies, self._owner, self._where, self._pose, self._category, self._doors, self._areas):
            table.clear()
        self._planned = None
        self._receptacles = {r.name: r for r in receptacles}
        self._designs = {r.name: design(self.catalogue.receptacles[r.name]) for r in receptacles}
        self._opened = {r.name for r in receptacles if r.opened}
        self._box((20.0, 20.0, 0.01), FLOOR, (3.5, 3.0, -0.01), 0.0)
        for r in receptacles:
            plan, container = self._designs[r.name], r.kind == "container"
            colour = receptacle_colour(r.name, container)
            door = plan.door
            panels: list[int] = []
            for part in plan.parts:
                body = self._part(r, part, colour)
                if container and door is not None and _front_panel(part, door):
                    panels.append(body)
            if container and door is not None:
                panels.append(self._part(r, door, DOOR))
            self._doors[r.name] = panels
            if r.name in self._opened:
                for body in panels:
                    self._move(body, _HIDDEN, _UPRIGHT)
        for obj in objects:
            self._category[obj.id] = obj.category
            self._bodies[obj.id] = self._object(obj)
            for body in self._bodies[obj.id]:
                self._owner[body] = obj.id
            self._where[obj.id] = obj.receptacle
            self._pose[obj.id] = (obj.position, obj.orientation)

    def _object(self, obj: ObjectLike) -> list[int]:
        """The bodies drawing an object, one per coloured part, all at the object's pose."""
        spec = self.catalogue.categories[obj.category]
        if self.shapes is not None and self.shapes.shape(obj.category).source != "primitive":
            parts = [(self.shapes.shape(obj.category).mesh, object_colour(spec.colour))]
        else:
            parts = [(part.mesh, part.colour) for part in visual_model(spec)]
        if obj.category not in self._models:
            self._models[obj.category] = (np.vstack([mesh.triangles for mesh, _ in parts]), np.vstack([mesh.face_normals for mesh, _ in parts]))
            self._hulls[obj.category] = trimesh.convex.convex_hull(np.vstack([mesh.vertices for mesh, _ in parts])).vertices
        bodies = []
        for index, (mesh, colour) in enumerate(parts):
            key = (obj.category, index)
            if key not in self._visual:
                shaded = mesh.smooth_shaded
                self._visual[key] = pybullet.createVisualShape(
                    pybullet.GEOM_MESH, vertices=shaded.vertices.tolist(), indices=shaded.faces.reshape(-1).tolist(),
                    normals=shaded.vertex_normals.tolist(), rgbaColor=(*colour, 1.0), physicsClientId=self.client)
            bodies.append(pybullet.createMultiBody(0, -1, self._visual[key], basePosition=obj.position,
                                                   baseOrientation=obj.orientation, physicsClientId=self.client))
        return bodies

    def _move(self, body: int, position: tuple[float, float, float], orientation: tuple[float, float, float, float]) -> None:
        pybullet.resetBasePositionAndOrientation(body, position, orientation, physicsClientId=self.client)

    def _support(self, receptacle: str) -> SupportRegion:
        """Where objects the agent places go: the receptacle's largest support region."""
        return max(self._designs[receptacle].regions, key=lambda region: region.area)

    def _place(self, obj: str, receptacle: str) -> tuple[float, float, float]:
        """A free spot for a placed object: the grid point of the support nearest its centre clear of the others, else the centre."""
        r, region = self._receptacles[receptacle], self._support(receptacle)
        sx, sy, sz = self.catalogue.categories[self._category[obj]].size
        reach = math.hypot(sx, sy) / 2
        others = [(self._pose[o][0], math.hypot(*self.catalogue.categories[self._category[o]].size[:2]) / 2)
                  for o, at in self._where.items() if at == receptacle and o != obj]
        step = 0.05
        columns, rows = int(max(0.0, region.half_x - sx / 2) / step), int(max(0.0, region.half_y - sy / 2) / step)
        grid = sorted(((i * step, j * step) for i in range(-columns, columns + 1) for j in range(-rows, rows + 1)), key=lambda p: (abs(p[0]) + abs(p[1]), p))
        for dx, dy in grid:
            x, y, _ = self._local(r, region.cx + dx, region.cy + dy, 0.0)
            if all(math.hypot(x - p[0], y - p[1]) >= reach + radius + SPACING for p, radius in others):
                return (x, y, r.position[2] + region.z + sz / 2)
        return self._local(r, region.cx, region.cy, region.z + sz / 2)

    def arrangement(self) -> Arrangement:
        """Where each object is and how it stands: with the location and its door, all the overview depends on.

        Where a placed object lands depends on where the others stood when it was placed, so two
        histories that end with the same `where` can draw different pictures; this tells them apart.
        """
        return tuple((obj, self._where[obj], self._pose[obj]) for obj in self._bodies)

    def restore(self, arrangement: Arrangement) -> None:
        """Stand the objects as `arrangement` (one this camera's episode gave) says, so that another copy's history draws on."""
        for obj, receptacle, pose in arrangement:
            if self._pose[obj] != pose:
                for body in self._bodies[obj]:
                    self._move(body, *pose)
            self._where[obj], self._pose[obj] = receptacle, pose

    def moved(self, arrangement: Arrangement, where: Mapping[str, str | None]) -> Arrangement:
        """`arrangement` after its objects go to `where`, placed as `render` would place them (the doors stay as they are)."""
        self.restore(arrangement)
        self._arrange(where, self._opened)
        return self.arrangement()

    def render(self, location: str, where: Mapping[str, str | None], opened: Set[str]) -> np.ndarray:
        """The view from `location` after moving bodies to `where` (object -> receptacle, None when held).

        Of `opened`, only the container at `location` shows open (see the module docstring).
        """
        return self.frame(location, where, opened).rgb

    def frame(self, location: str, where: Mapping[str, str | None], opened: Set[str], segment: bool = False) -> Frame:
        """Like `render`; with `segment`, also the pixels each object covers (pybullet's segmentation mask)."""
        self._arrange(where, opened & {location})
        return self._draw(self._shot(location), segment)

    def frames(self, location: str, where: Mapping[str, str | None], opened: Set[str], segment: bool = False) -> tuple[Frame, ...]:
        """Every view from `location` (scenes/views.py): the overview `frame` draws, then close-ups of what it draws too small."""
        self._arrange(where, opened & {location})
        return tuple(self._draw(view.shot, segment, view.label) for view in self.views(location))

    def _arrange(self, where: Mapping[str, str | None], opened: Set[str]) -> None:
        """Move the bodies to `where` (object -> receptacle, None when held) and show the doors of `opened` open."""
        for obj, receptacle in where.items():
            if self._where.get(obj) == receptacle:
                continue
            self._where[obj] = receptacle
            self._pose[obj] = (_HIDDEN if receptacle is None else self._place(obj, receptacle), _UPRIGHT)
            for body in self._bodies[obj]:
                self._move(body, *self._pose[obj])
        for name in self._opened ^ opened:
            self._show_door(name, name not in opened)
        self._opened = set(opened)

    def _draw(self, shot: Shot, segment: bool, label: str = "") -> Frame:
        view = pybullet.computeViewMatrix(shot.eye, shot.target, (0.0, 0.0, 1.0))
        flags = 0 if segment else pybullet.ER_NO_SEGMENTATION_MASK
        light = tuple(e - t for e, t in zip(shot.eye, shot.target))
        _, _, rgba, _, mask = pybullet.getCameraImage(
            self.width, self.height, view, self._projection, renderer=pybullet.ER_TINY_RENDERER, shadow=0,
            lightDirection=(light[0], light[1], light[2] + 1.0), flags=flags, physicsClientId=self.client, **LIGHT)
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(self.height, self.width, 4)[:, :, :3].copy()
        if not segment:
            return Frame(rgb, label=label)
        objects = tuple(self._bodies)
        index = {obj: i for i, obj in enumerate(objects)}
        lookup = np.full(max(self._owner, default=0) + 2, -1, dtype=np.int32)
        for body, obj in self._owner.items():
            lookup[body] = index[obj]
        bodies = np.asarray(mask, dtype=np.int64).reshape(self.height, self.width)
        labels = np.where((bodies >= 0) & (bodies < len(lookup)), lookup[np.clip(bodies, 0, len(lookup) - 1)], -1)
        return Frame(rgb, objects, labels, label)

    def views(self, location: str) -> tuple[View, ...]:
        """The views from `location` as the bodies stand now: the overview, then its close-ups, top level first, left to right.

        A closed container gets no close-ups: the number of views must not tell what is inside.
        """
        receptacle = self._receptacles.get(location)
        shown = sorted(o for o, at in self._where.items() if at == location)
        key = (location, location in self._opened, tuple((o, self._pose[o]) for o in shown))
        if self._planned is not None and self._planned[0] == key:
            return self._planned[1]
        overview = self._shot(location)
        if receptacle is None or location == START:
            views: tuple[View, ...] = (View(overview, "the room from above"),)
        elif receptacle.kind == "container" and location not in self._opened:
            views = (View(overview, f"the whole {self._noun(location)}"),)
        else:
            views = (View(overview, f"the whole {self._noun(location)}"), *self._close_ups(receptacle, shown, overview))
        self._planned = (key, views)
        return views

    def _close_ups(self, receptacle: ReceptacleLike, shown: Sequence[str], overview: Shot) -> list[View]:
        plan = self._designs[receptacle.name]
        front = (-math.sin(receptacle.yaw), math.cos(receptacle.yaw))
        solids = self._solids(receptacle, shown)
        targets = [Target(self._corners(o), self._samples(o), k, lambda direction, sight, o=o: self._area(o, receptacle.name, front, direction, sight))
                   for k, o in enumerate(shown)]
        heights = sorted({region.z for region in plan.regions})
        right = view_axes(front, SURFACE_PITCH)[1]
        centre = np.asarray(self._local(receptacle, 0.0, 0.0, 0.0))

        def level(obj: str) -> int:  # the highest support level at or below the object's bottom
            bottom = float(self._corners(obj)[:, 2].min()) - receptacle.position[2]
            return max([k for k, z in enumerate(heights) if z <= bottom + 0.02], default=0)

        views = []
        for members, direction, shot in close_ups(targets, solids, overview, front, self._directions(receptacle, plan)):
            levels = [level(shown[i]) for i in members]
            offset = float((np.asarray(shot.target) - centre) @ right) / (receptacle.size[0] / 2)
            label = close_up_label(self._noun(receptacle.name), levels, len(heights), offset, direction[1])
            views.append((-max(levels), offset, View(shot, label)))
        return [view for *_, view in sorted(views, key=lambda entry: entry[:2])]

    def _directions(self, receptacle: ReceptacleLike, plan: Design) -> list[Direction]:
        """Where close-ups may look from, the overview's direction first: steeper over surfaces and rims, steeper or
        shallower into containers, then turned to either side."""
        first = self._pitch(receptacle, plan)
        pitches = (first, first + 15.0, first - 15.0) if receptacle.kind == "container" else tuple(dict.fromkeys((first, BASIN_PITCH, STEEP_PITCH)))
        return [(pitch, 0.0) for pitch in pitches] + [(pitch, turn) for pitch in pitches[:2] for turn in (TURN, -TURN)]

    def _solids(self, receptacle: ReceptacleLike, shown: Sequence[str]) -> Boxes:
        """The boxes that may hide a shown object: those objects' own boxes (in `shown` order), then the receptacle's drawn parts."""
        plan = self._designs[receptacle.name]
        parts = [part for part in plan.parts if receptacle.name not in self._opened or plan.door is None or not _front_panel(part, plan.door)]
        if plan.door is not None and receptacle.name not in self._opened:
            parts.append(plan.door)
        turn = quaternion_matrix(yaw_quaternion(receptacle.yaw))
        centres = [self._pose[o][0] for o in shown] + [self._local(receptacle, *part.centre) for part in parts]
        rotations = [quaternion_matrix(self._pose[o][1]) for o in shown] + [turn] * len(parts)
        halves = [np.asarray(self.catalogue.categories[self._category[o]].size) / 2 for o in shown] + [part.half for part in parts]
        return Boxes(np.asarray(centres, dtype=np.float64), np.asarray(rotations, dtype=np.float64), np.asarray(halves, dtype=np.float64))

    def _samples(self, obj: str) -> np.ndarray:
        """27 points inside an object: a 3 x 3 x 3 grid over the middle 60% of its box."""
        position, orientation = self._pose[obj]
        half = np.asarray(self.catalogue.categories[self._category[obj]].size) / 2
        return (_SAMPLE_GRID * 0.6 * half) @ quaternion_matrix(orientation).T + np.asarray(position)

    def _area(self, obj: str, location: str, front: tuple[float, float], direction: Direction, sight: np.ndarray) -> float:
        """An object's silhouette seen along `sight`: its model's, rasterised along the line of sight from `direction`
        (cached), scaled by how its convex hull's silhouette changes from there to `sight`."""
        position, orientation = self._pose[obj]
        key = (obj, location, (position, orientation), direction)
        rotation = quaternion_matrix(orientation)
        hull = self._hulls[self._category[obj]] @ rotation.T
        axes = view_axes(heading(front, direction[1]), direction[0])
        if key not in self._areas:
            triangles, normals = self._models[self._category[obj]]
            self._areas[key] = (silhouette_area(triangles @ rotation.T, normals @ rotation.T, *axes), hull_area(hull, axes[0]))
        exact, along_axis = self._areas[key]
        return exact * hull_area(hull, sight) / along_axis if along_axis > 0 else 0.0

    def _noun(self, receptacle: str) -> str:
        return self.catalogue.receptacles[receptacle].noun

    def _show_door(self, name: str, shut: bool) -> None:
        r, plan = self._receptacles[name], self._designs[name]
        parts = [p for p in plan.parts if plan.door is not None and _front_panel(p, plan.door)]
        if plan.door is not None:
            parts.append(plan.door)
        for body, part in zip(self._doors.get(name, ()), parts):
            if shut:
                self._move(body, self._local(r, *part.centre), yaw_quaternion(r.yaw))
            else:
                self._move(body, _HIDDEN, _UPRIGHT)

    def _shot(self, location: str) -> Shot:
        receptacle = self._receptacles.get(location)
        if receptacle is None or location == START:  # at the start: overlook the room from above its middle
            xs = [r.position[0] for r in self._receptacles.values()]
            ys = [r.position[1] for r in self._receptacles.values()]
            cx, cy = (min(xs) + max(xs)) / 2, (min(ys) + max(ys)) / 2
            return Shot((cx, cy - 3.2, 4.2), (cx, cy, 0.3))
        plan = self._designs[location]
        closed = receptacle.kind == "container" and location not in self._opened
        shown = [] if closed else [o for o, at in self._where.items() if at == location]  # shut, what it holds is not seen
        if shown:
            points = np.vstack([self._corners(o) for o in shown])
        else:  # nothing to see: the support regions, or a closed container's front, from its geometry alone
            regions = plan.regions if not closed else ()
            points = np.array([self._local(receptacle, region.cx + a * region.half_x, region.cy + b * region.half_y, region.z)
                               for region in regions for a in (-1, 1) for b in (-1, 1)]
                              or [self._local(receptacle, a * receptacle.size[0] / 2, receptacle.size[1] / 2, z)
                                  for a in (-1, 1) for z in (0.0, receptacle.size[2])])
        front = (-math.sin(receptacle.yaw), math.cos(receptacle.yaw))
        return frame(points, front, self._pitch(receptacle, plan))

    def _pitch(self, receptacle: ReceptacleLike, plan: Design) -> float:
        """Into a container under its roof; steeply over a rim in front of an open support (a basin); else 45 degrees."""
        if receptacle.kind == "container":
            return CONTAINER_PITCH
        rimmed = any(part.centre[1] - part.half[1] >= region.cy + region.half_y and part.centre[2] + part.half[2] > region.z + 0.1
                     for region in plan.regions if region.clearance is None for part in plan.parts)
        return BASIN_PITCH if rimmed else SURFACE_PITCH

    def _corners(self, obj: str) -> np.ndarray:
        position, orientation = self._pose[obj]
        half = np.asarray(self.catalogue.categories[self._category[obj]].size) / 2
        return box_corners(np.asarray(position), quaternion_matrix(orientation), half)
