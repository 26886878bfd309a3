"""What each object category looks like to the camera: a few coloured trimesh parts with the category's proportions.

Drawing only: physics and the rest poses keep the collision hulls of scenes/geometry.py. Each model
is built procedurally (no file is read or downloaded) in the object's own frame, x along its longest
side as in the catalogue, then fitted as a whole to the catalogue's bounding box, so it fills exactly
the box the planner, the placement and the settled poses use. A screwdriver is a handle and a shaft,
a mug has a handle, a banana is curved; where two categories share a form their colours differ.
Models are built once per category in a process (like the rest poses, kept in a module cache).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import trimesh

from langbench.scenes.palette import Colour, object_colour
from langbench.world import Category

SECTIONS = 14  # facets around a round part: enough to look round at 336 px, few enough to draw fast


@dataclass(frozen=True, slots=True)
class VisualPart:
    """One single-coloured piece of a model: a mesh in the object's frame and its colour."""

    mesh: trimesh.Trimesh
    colour: Colour


Parts = list[tuple[trimesh.Trimesh, Colour]]

# detail colours (the main colour of every model is its catalogue colour)
STEEL: Colour = (0.72, 0.74, 0.78)
DARK: Colour = (0.12, 0.12, 0.13)
WOOD: Colour = (0.62, 0.42, 0.22)
STEM: Colour = (0.35, 0.22, 0.1)
LEAF: Colour = (0.2, 0.6, 0.15)
PAGES: Colour = (0.97, 0.95, 0.88)
TAPE: Colour = (0.85, 0.75, 0.55)
GRIP: Colour = (0.15, 0.25, 0.6)
SCOUR: Colour = (0.1, 0.5, 0.2)
CAP: Colour = (0.95, 0.95, 0.95)
ACCENT: Colour = (0.85, 0.15, 0.1)
CUBE_FACES: tuple[Colour, ...] = ((0.85, 0.1, 0.1), (1.0, 0.55, 0.1), (0.15, 0.3, 0.85), (0.2, 0.65, 0.25), (0.95, 0.85, 0.15), (0.97, 0.97, 0.97))


def _box(extents: tuple[float, float, float], centre: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> trimesh.Trimesh:
    return trimesh.creation.box(extents=extents, transform=trimesh.transformations.translation_matrix(centre))


def _axis_transform(axis: str, centre: tuple[float, float, float]) -> np.ndarray:
    """A transform taking z to `axis` ('x', 'y' or 'z'), then moving to `centre`."""
    rotation = {"x": trimesh.transformations.rotation_matrix(math.pi / 2, (0, 1, 0)),
                "y": trimesh.transformations.rotation_matrix(math.pi / 2, (1, 0, 0)), "z": np.eye(4)}[axis]
    return trimesh.transformations.translation_matrix(centre) @ rotation


def _cylinder(radius: float, length: float, axis: str = "z", centre: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> trimesh.Trimesh:
    return trimesh.creation.cylinder(radius=radius, height=length, sections=SECTIONS, transform=_axis_transform(axis, centre))


def _ellipsoid(radii: tuple[float, float, float], centre: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> trimesh.Trimesh:
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
    mesh.apply_scale(radii)
    mesh.apply_translation(centre)
    return mesh


def _ring(major: float, minor: float, axis: str = "z", centre: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> trimesh.Trimesh:
    mesh = trimesh.creation.torus(major_radius=major, minor_radius=minor, major_sections=SECTIONS + 2, minor_sections=6)
    mesh.apply_transform(_axis_transform(axis, centre))
    return mesh


def _lathe(profile: list[tuple[float, float]]) -> trimesh.Trimesh:
    """A solid of revolution about z from (radius, height) points, bottom to top."""
    return trimesh.creation.revolve(np.asarray(profile, dtype=np.float64), sections=SECTIONS + 2)


def _tube(path: np.ndarray, radii: np.ndarray, sides: int = 10) -> trimesh.Trimesh:
    """A closed tube of circular sections of `radii` along a polyline `path` (n x 3) that bends in the x-y plane."""
    tangents = np.gradient(path, axis=0)
    tangents /= np.linalg.norm(tangents, axis=1, keepdims=True)
    up = np.array([0.0, 0.0, 1.0])
    sides_dir = np.cross(tangents, up)
    sides_dir /= np.linalg.norm(sides_dir, axis=1, keepdims=True)
    angles = np.linspace(0, 2 * math.pi, sides, endpoint=False)
    rings = path[:, None, :] + radii[:, None, None] * (np.cos(angles)[None, :, None] * sides_dir[:, None, :] + np.sin(angles)[None, :, None] * up)
    vertices = np.vstack([rings.reshape(-1, 3), path[0], path[-1]])
    n, faces = len(path), []
    for i in range(n - 1):
        for j in range(sides):
            a, b, c, d = i * sides + j, i * sides + (j + 1) % sides, (i + 1) * sides + j, (i + 1) * sides + (j + 1) % sides
            faces += [(a, c, b), (b, c, d)]
    start, end = n * sides, n * sides + 1
    faces += [(start, (j + 1) % sides, j) for j in range(sides)]
    faces += [(end, (n - 1) * sides + j, (n - 1) * sides + (j + 1) % sides) for j in range(sides)]
    mesh = trimesh.Trimesh(vertices, np.asarray(faces), process=True)
    mesh.fix_normals()
    return mesh


def _ball(c: Colour) -> Parts:
    return [(_ellipsoid((1, 1, 1)), c), (_ring(1.0, 0.06, "x"), CAP)]


def _clamp(c: Colour) -> Parts:
    frame = [_box((0.09, 0.03, 0.02), (0.0, 0, 0.05)), _box((0.09, 0.03, 0.02), (0.0, 0, -0.05)), _box((0.02, 0.03, 0.12), (-0.035, 0, 0))]
    return [(trimesh.util.concatenate(frame), c), (_cylinder(0.006, 0.08, "z", (0.03, 0, 0.0)), STEEL), (_box((0.03, 0.03, 0.012), (0.03, 0, -0.035)), STEEL)]


def _hammer(c: Colour) -> Parts:
    return [(_box((0.26, 0.03, 0.025), (-0.03, 0, 0)), WOOD), (_box((0.05, 0.12, 0.03), (0.135, 0, 0)), c)]


def _screwdriver(c: Colour) -> Parts:
    handle = trimesh.util.concatenate([_cylinder(0.015, 0.08, "x", (-0.06, 0, 0)), _ellipsoid((0.012, 0.015, 0.015), (-0.1, 0, 0))])
    return [(handle, c), (_cylinder(0.004, 0.11, "x", (0.04, 0, 0)), STEEL), (_box((0.012, 0.008, 0.002), (0.095, 0, 0)), STEEL)]


def _padlock(c: Colour) -> Parts:
    shackle = _ring(0.017, 0.004, "y", (0.0, 0, 0.025))
    keep = shackle.vertices[:, 2] >= 0.02
    shackle.update_faces(keep[shackle.faces].all(axis=1))
    legs = [_cylinder(0.004, 0.02, "z", (x, 0, 0.02)) for x in (-0.017, 0.017)]
    return [(_box((0.05, 0.02, 0.05), (0, 0, -0.015)), c), (trimesh.util.concatenate([shackle, *legs]), DARK)]


def _scissors(c: Colour) -> Parts:
    rings = [_ring(0.016, 0.005, "z", (-0.075, y, 0)) for y in (-0.02, 0.02)]
    blades = [_box((0.12, 0.012, 0.004), (0.04, y, 0)) for y in (-0.004, 0.004)]
    for blade, turn in zip(blades, (0.08, -0.08)):
        blade.apply_transform(trimesh.transformations.rotation_matrix(turn, (0, 0, 1), (-0.02, 0, 0)))
    return [(trimesh.util.concatenate(rings), c), (trimesh.util.concatenate(blades), STEEL)]


def _block(c: Colour) -> Parts:
    return [(_box((0.05, 0.05, 0.05)), c), (_box((0.03, 0.052, 0.03)), CAP)]


def _drill(c: Colour) -> Parts:
    body = _cylinder(0.03, 0.12, "x", (-0.01, 0, 0.05))
    return [(body, c), (_box((0.04, 0.035, 0.12), (-0.04, 0, -0.03)), DARK), (_box((0.07, 0.05, 0.025), (-0.04, 0, -0.09)), c),
            (_cylinder(0.012, 0.03, "x", (0.065, 0, 0.05)), DARK), (_cylinder(0.003, 0.04, "x", (0.1, 0, 0.05)), STEEL)]


def _spatula(c: Colour) -> Parts:
    return [(_box((0.2, 0.025, 0.012), (-0.065, 0, 0)), c), (_box((0.12, 0.08, 0.006), (0.105, 0, -0.004)), c), (_box((0.04, 0.027, 0.014), (-0.14, 0, 0)), ACCENT)]


def _knife(c: Colour) -> Parts:
    blade = _box((0.13, 0.026, 0.003), (0.045, 0, 0))
    tip = blade.vertices[:, 0] > 0.1
    blade.vertices[tip & (blade.vertices[:, 1] > 0), 1] = -0.006  # a point along the back
    return [(_box((0.09, 0.02, 0.02), (-0.065, 0, 0)), DARK), (blade, c)]


def _spoon(c: Colour) -> Parts:
    return [(_box((0.11, 0.012, 0.005), (-0.03, 0, 0.004)), c), (_ellipsoid((0.028, 0.02, 0.008), (0.055, 0, 0)), c)]


def _plate(c: Colour) -> Parts:
    return [(_lathe([(0.0, 0.0), (0.09, 0.0), (0.13, 0.02), (0.12, 0.02), (0.085, 0.005), (0.0, 0.005)]), c), (_ring(0.1, 0.003, "z", (0, 0, 0.008)), GRIP)]


def _sponge(c: Colour) -> Parts:
    return [(_box((0.11, 0.07, 0.03), (0, 0, -0.005)), c), (_box((0.11, 0.07, 0.01), (0, 0, 0.015)), SCOUR)]


def _cleanser(c: Colour) -> Parts:
    body = _lathe([(0.0, 0.0), (0.035, 0.0), (0.035, 0.13), (0.012, 0.16), (0.0, 0.16)])
    body.apply_scale((1.0, 0.7, 1.0))
    return [(body, c), (_cylinder(0.01, 0.04, "z", (0, 0, 0.18)), CAP), (_box((0.05, 0.036, 0.05), (0, 0.0, 0.06)), CAP)]


def _plum(c: Colour) -> Parts:
    return [(_ellipsoid((0.025, 0.025, 0.023)), c), (_cylinder(0.002, 0.008, "z", (0, 0, 0.025)), STEM)]


def _pear(c: Colour) -> Parts:
    body = _lathe([(0.0, 0.0), (0.025, 0.003), (0.035, 0.02), (0.033, 0.04), (0.02, 0.06), (0.015, 0.075), (0.008, 0.085), (0.0, 0.087)])
    return [(body, c), (_cylinder(0.002, 0.015, "z", (0, 0, 0.092)), STEM)]


def _peach(c: Colour) -> Parts:
    return [(_ellipsoid((0.035, 0.035, 0.033)), c), (_ellipsoid((0.012, 0.005, 0.002), (0.008, 0, 0.034)), LEAF)]


def _apple(c: Colour) -> Parts:
    body = _lathe([(0.0, 0.004), (0.02, 0.0), (0.036, 0.012), (0.04, 0.03), (0.036, 0.05), (0.02, 0.06), (0.0, 0.055)])
    return [(body, c), (_cylinder(0.002, 0.018, "z", (0, 0, 0.062)), STEM), (_ellipsoid((0.012, 0.006, 0.002), (0.01, 0, 0.064)), LEAF)]


def _lemon(c: Colour) -> Parts:
    body = _lathe([(0.0, 0.0), (0.006, 0.006), (0.028, 0.025), (0.03, 0.04), (0.028, 0.055), (0.006, 0.074), (0.0, 0.08)])
    return [(body, c)]


def _can(c: Colour) -> Parts:
    return [(_cylinder(0.035, 0.1), c), (_cylinder(0.032, 0.01, "z", (0, 0, 0.055)), STEEL), (_cylinder(0.032, 0.01, "z", (0, 0, -0.055)), STEEL)]


def _cardboard_box(c: Colour) -> Parts:
    return [(_box((0.16, 0.06, 0.2)), c), (_box((0.03, 0.062, 0.202)), TAPE)]


def _banana(c: Colour) -> Parts:
    t = np.linspace(-1.0, 1.0, 11)
    path = np.stack([0.09 * t, 0.03 * (t**2), np.zeros_like(t)], axis=1)
    radii = 0.016 * np.sqrt(np.clip(1 - 0.85 * t**2, 0.05, None))
    return [(_tube(path, radii), c), (_cylinder(0.004, 0.012, "x", (-0.095, 0.03, 0)), STEM)]


def _strawberry(c: Colour) -> Parts:
    body = _lathe([(0.0, 0.0), (0.008, 0.006), (0.015, 0.02), (0.014, 0.03), (0.0, 0.031)])
    leaves = _lathe([(0.0, 0.029), (0.016, 0.03), (0.016, 0.033), (0.0, 0.036)])
    return [(body, c), (leaves, LEAF)]


def _lego(c: Colour) -> Parts:
    studs = [_cylinder(0.0045, 0.006, "z", (x, y, 0.011)) for x in (-0.022, -0.0075, 0.0075, 0.022) for y in (-0.0075, 0.0075)]
    return [(trimesh.util.concatenate([_box((0.06, 0.03, 0.017)), *studs]), c)]


def _rubiks_cube(_: Colour) -> Parts:
    parts: Parts = [(_box((0.058, 0.058, 0.058)), DARK)]
    tiles = (-0.019, 0.0, 0.019)
    for index, colour in enumerate(CUBE_FACES):
        axis, sign = index // 2, 1 if index % 2 == 0 else -1
        faces = []
        for a in tiles:
            for b in tiles:
                centre = [a, b]
                centre.insert(axis, sign * 0.0295)
                extents = [0.016, 0.016]
                extents.insert(axis, 0.002)
                faces.append(_box(tuple(extents), tuple(centre)))  # type: ignore[arg-type]
        parts.append((trimesh.util.concatenate(faces), colour))
    return parts


def _book(c: Colour) -> Parts:
    covers = [_box((0.23, 0.16, 0.004), (0, 0, z)) for z in (-0.013, 0.013)]
    spine = _box((0.23, 0.006, 0.03), (0, -0.077, 0))
    return [(trimesh.util.concatenate([*covers, spine]), c), (_box((0.22, 0.15, 0.022), (0.003, 0.003, 0)), PAGES)]


def _bowl(c: Colour) -> Parts:
    shell = _lathe([(0.0, 0.0), (0.045, 0.0), (0.07, 0.025), (0.08, 0.06), (0.074, 0.06), (0.064, 0.028), (0.04, 0.008), (0.0, 0.008)])
    return [(shell, c), (_ring(0.077, 0.003, "z", (0, 0, 0.058)), GRIP)]


def _cup(c: Colour) -> Parts:
    shell = _lathe([(0.0, 0.0), (0.03, 0.0), (0.04, 0.1), (0.036, 0.1), (0.027, 0.006), (0.0, 0.006)])
    return [(shell, c), (_lathe([(0.031, 0.06), (0.038, 0.06), (0.039, 0.075), (0.032, 0.075)]), ACCENT)]


def _mug(c: Colour) -> Parts:
    shell = _lathe([(0.0, 0.0), (0.045, 0.0), (0.045, 0.1), (0.04, 0.1), (0.04, 0.008), (0.0, 0.008)])
    handle = _ring(0.025, 0.006, "y", (0.05, 0, 0.05))
    handle.update_faces((handle.vertices[:, 0] >= 0.04)[handle.faces].all(axis=1))
    return [(trimesh.util.concatenate([shell, handle]), c), (_cylinder(0.039, 0.004, "z", (0, 0, 0.085)), WOOD)]


def _lid(c: Colour) -> Parts:
    dome = _lathe([(0.0, 0.0), (0.09, 0.0), (0.088, 0.006), (0.06, 0.016), (0.0, 0.02)])
    return [(dome, c), (_cylinder(0.012, 0.012, "z", (0, 0, 0.024)), DARK)]


def _toy_airplane(c: Colour) -> Parts:
    body = trimesh.util.concatenate([_cylinder(0.013, 0.17, "x", (0.0, 0, 0.02)), _ellipsoid((0.02, 0.013, 0.013), (0.085, 0, 0.02))])
    wings = trimesh.util.concatenate([_box((0.05, 0.2, 0.006), (0.015, 0, 0.018)), _box((0.03, 0.08, 0.005), (-0.075, 0, 0.025))])
    return [(body, c), (wings, ACCENT), (_box((0.03, 0.005, 0.045), (-0.078, 0, 0.04)), ACCENT)]


def _wrench(c: Colour) -> Parts:
    jaw = _ring(0.022, 0.006, "z", (0.1, 0, 0))
    jaw.update_faces((jaw.vertices[:, 0] <= 0.112)[jaw.faces].all(axis=1))
    eye = _ring(0.017, 0.006, "z", (-0.105, 0, 0))
    return [(trimesh.util.concatenate([_box((0.18, 0.018, 0.008)), jaw, eye]), c), (_box((0.1, 0.022, 0.012), (-0.01, 0, 0)), GRIP)]


def _plain(category: Category) -> Callable[[Colour], Parts]:
    """A category without a model of its own: its catalogue primitive, so a grown catalogue still draws."""
    def build(colour: Colour) -> Parts:
        from langbench.scenes.geometry import primitive_mesh

        return [(primitive_mesh(category)[0], colour)]
    return build


MODELS: dict[str, Callable[[Colour], Parts]] = {
    "ball": _ball, "clamp": _clamp, "hammer": _hammer, "screwdriver": _screwdriver, "padlock": _padlock, "scissors": _scissors,
    "block": _block, "drill": _drill, "spatula": _spatula, "knife": _knife, "spoon": _spoon, "plate": _plate, "sponge": _sponge,
    "cleanser": _cleanser, "plum": _plum, "pear": _pear, "peach": _peach, "apple": _apple, "lemon": _lemon, "can": _can,
    "box": _cardboard_box, "banana": _banana, "strawberry": _strawberry, "lego": _lego, "rubiks_cube": _rubiks_cube, "book": _book,
    "bowl": _bowl, "cup": _cup, "mug": _mug, "orange": _peach, "lid": _lid, "toy_airplane": _toy_airplane, "wrench": _wrench,
}


def _fitted(parts: Parts, size: tuple[float, float, float]) -> tuple[VisualPart, ...]:
    """All parts moved and scaled together so that their joint bounding box is the catalogue box, centred."""
    low = np.min([mesh.bounds[0] for mesh, _ in parts], axis=0)
    high = np.max([mesh.bounds[1] for mesh, _ in parts], axis=0)
    scale = np.asarray(size) / np.maximum(high - low, 1e-9)
    fitted = []
    for mesh, colour in parts:
        mesh = mesh.copy()
        mesh.apply_translation(-(low + high) / 2)
        mesh.apply_scale(scale)
        fitted.append(VisualPart(mesh, colour))
    return tuple(fitted)


_CACHE: dict[tuple[str, tuple[float, float, float], str], tuple[VisualPart, ...]] = {}


def visual_model(category: Category) -> tuple[VisualPart, ...]:
    """The coloured parts drawing a category, in its frame and fitted to its catalogue box; built once per process."""
    key = (category.name, category.size, category.colour)
    model = _CACHE.get(key)
    if model is None:
        build = MODELS.get(category.name) or _plain(category)
        model = _CACHE[key] = _fitted(build(object_colour(category.colour)), category.size)
    return model
