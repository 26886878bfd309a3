"""Pictures of an episode: a top-down plan (matplotlib) and the robot's RGB view (the env's camera).

The plan draws the house from its seeded plan (walls, furniture parts) and the objects at their
stored, settled poses. The ego picture is scenes/camera.py's HouseCamera, the very camera of the
environment's observation: every view an agent standing there receives (env.views(): the overview,
then its close-ups), side by side in one PNG. Both use the one
palette of scenes/palette.py.
"""

from __future__ import annotations

import enum
import math
import os
import textwrap
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from langbench.domain import START
from langbench.errors import LangbenchError
from langbench.logic import from_json
from langbench.logic.expr import atoms
from langbench.scenes.geometry import ShapeLibrary, quaternion_matrix
from langbench.scenes.house import House, ReceptaclePlacement, house_by_id
from langbench.scenes.camera import Frame, HouseCamera
from langbench.scenes.palette import object_colour, receptacle_colour
from langbench.world import Catalogue

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from langbench.episodes import Episode

EGO_SIZE = 336  # side of each view of `render --view ego` by default: the env's own frame (rgb_size)
VIEW_GAP = 4  # white columns between the views of an ego picture
ROUTE = (0.85, 0.1, 0.45)
MARK = (0.0, 0.55, 0.95)  # the ring around objects the instruction is about
LABEL_POINTS = 8
MERGE_STOPS = 0.3  # metres: stops this close share one route label


class View(str, enum.Enum):
    """Which picture: the plan from above, or what the robot's head camera sees."""

    TOP = "top"
    EGO = "ego"


def episode_house(episode: "Episode", catalogue: Catalogue) -> House:
    """The seeded house an episode was made in; an unknown id is an error naming it."""
    house = house_by_id(episode.house_id, catalogue)
    if house is not None:
        return house
    raise LangbenchError(f"episode {episode.episode_id}: house {episode.house_id!r} is not in the house library")


def route(episode: "Episode", house: House) -> list[tuple[float, float, str]]:
    """The robot's stops along the stored plan: the start, then where it stands at each nav target."""
    return skill_route(episode.plan, house)


def skill_route(skills: list[str], house: House) -> list[tuple[float, float, str]]:
    """The robot's stops along any skill sequence (an agent's, or the plan): the start, then each nav target in the house."""
    x, y, _ = house.start_pose()
    stops = [(x, y, "start")]
    for step in skills:
        if step.startswith("nav(") and step[4:-1] in house.receptacles:
            ax, ay, _ = house.receptacles[step[4:-1]].approach()
            stops.append((ax, ay, step[4:-1]))
    return stops


def object_outline(vertices: tuple[tuple[float, float, float], ...], position: tuple[float, float, float],
                   orientation: tuple[float, float, float, float]) -> np.ndarray:
    """An object's convex hull seen from above, at its pose (upright or lying on its side)."""
    from scipy.spatial import ConvexHull

    flat = (np.asarray(vertices) @ quaternion_matrix(orientation).T)[:, :2] + np.asarray(position[:2])
    return flat[ConvexHull(flat).vertices]


def _rectangle(x: float, y: float, hx: float, hy: float, yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([(x + c * a - s * b, y + s * a + c * b) for a, b in ((-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy))])


def _label_spot(house: House, placement: ReceptaclePlacement, characters: int) -> tuple[float, float]:
    """Just in front of the receptacle, slid along its wall so that the label stays inside the room."""
    half_text = 0.045 * characters + 0.1  # metres, at the 7 pt font of an 8 inch wide plan
    length = placement.wall.frame(house.width, house.depth)[2]
    along = min(max(placement.offset, half_text), length - half_text) - placement.offset
    return placement.to_world(-along, placement.size[1] / 2 + 0.12)  # local +x points against the offsets


def instruction_objects(episode: "Episode", catalogue: Catalogue) -> set[str]:
    """Ids of the objects the instruction is about: the goal's constants and every object of a type it names."""
    ids = {obj.id for obj in episode.objects}
    named = {term for atom in atoms(from_json(episode.goal)) for term in atom.args if term in ids}
    types = {value for value in episode.binding.values() if value in catalogue.categories or value in catalogue.groups}
    named |= {obj.id for obj in episode.objects if any(catalogue.is_a(obj.category, kind) for kind in types)}
    return named


def metres_per_point(house: House) -> float:
    """How many metres one typographic point covers on the top plan (8 inches wide for the house plus margins)."""
    return (house.width + 0.4) / (8 * 72)


def stop_groups(stops: list[tuple[float, float, str]]) -> list[tuple[float, float, list[int]]]:
    """Stops closer than MERGE_STOPS share one label ("1,3"), so a revisited place never gets two numbers on top of each other."""
    groups: list[tuple[float, float, list[int]]] = []
    for number, (x, y, _) in enumerate(stops):
        for gx, gy, numbers in groups:
            if math.hypot(gx - x, gy - y) < MERGE_STOPS:
                numbers.append(number)
                break
        else:
            groups.append((x, y, [number]))
    return groups


def _label_half(text: str, metres_per_point: float) -> tuple[float, float]:
    """Half width and half height, in metres, of the box a stop label covers (with a little margin)."""
    return 0.32 * LABEL_POINTS * metres_per_point * len(text) + 0.03, 0.6 * LABEL_POINTS * metres_per_point + 0.02


def stop_labels(stops: list[tuple[float, float, str]], metres_per_point: float) -> list[tuple[float, float, str]]:
    """Where each route label goes: the nearest spot around its stop whose box overlaps no label placed before it."""
    placed: list[tuple[float, float, float, float]] = []  # centre x, y, half width, half height

    def free(x: float, y: float, hw: float, hh: float) -> bool:
        return all(abs(x - px) >= hw + pw or abs(y - py) >= hh + ph for px, py, pw, ph in placed)

    labels = []
    for x, y, numbers in stop_groups(stops):
        text = ",".join(map(str, numbers))
        hw, hh = _label_half(text, metres_per_point)
        spots = [(x + r * math.cos(a), y + r * math.sin(a)) for r in np.arange(1, 41) * 2 * hh
                 for a in np.radians([45, 135, 225, 315, 90, 270, 0, 180])]
        spot = next(((sx, sy) for sx, sy in spots if free(sx, sy, hw, hh)), None)
        if spot is None:  # every ring is taken (never in practice): above all labels placed so far
            spot = (x, max(py + ph for _, py, _, ph in placed) + hh)
        placed.append((*spot, hw, hh))
        labels.append((*spot, text))
    return labels


def _draw_house(axes: "Axes", house: House, catalogue: Catalogue, opened: set[str], named: set[str], wall: float) -> None:
    """Walls, furniture parts and receptacle names (those in `opened` marked open, those in `named` in bold)."""
    from matplotlib.patches import Polygon

    axes.add_patch(Polygon([(0, 0), (house.width, 0), (house.width, house.depth), (0, house.depth)], closed=True,
                           facecolor=(0.95, 0.93, 0.88), edgecolor="black", linewidth=wall))
    for name, placement in house.receptacles.items():
        colour = receptacle_colour(name, catalogue.receptacles[name].opens)
        for part in sorted(placement.design.parts, key=lambda p: p.centre[2] + p.half[2]):
            centre = placement.to_world(part.centre[0], part.centre[1])
            axes.add_patch(Polygon(_rectangle(*centre, part.half[0], part.half[1], placement.yaw), closed=True,
                                   facecolor=colour, edgecolor=(0.3, 0.3, 0.3), linewidth=0.5, alpha=0.9))
        text = catalogue.receptacles[name].display + (" (open)" if name in opened else "")
        axes.text(*_label_spot(house, placement, len(text)), text, ha="center", va="center", fontsize=7,
                  rotation=(math.degrees(placement.yaw) + 90) % 180 - 90, fontweight="bold" if name in named else "normal")


PLAN_MARGIN = 0.2  # metres of floor drawn around the house on the top plan


def render_house(house: House, catalogue: Catalogue, out: Path, pixels_per_metre: int = 60) -> None:
    """The house alone from above (walls, furniture, receptacle names) filling the picture edge to edge.

    The picture spans [-PLAN_MARGIN, width + PLAN_MARGIN] x [-PLAN_MARGIN, depth + PLAN_MARGIN] metres,
    north up, so a page can draw an episode's objects and routes over it in those coordinates.
    """
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot

    span = (house.width + 2 * PLAN_MARGIN, house.depth + 2 * PLAN_MARGIN)
    figure = pyplot.figure(figsize=(span[0] * pixels_per_metre / 100, span[1] * pixels_per_metre / 100), dpi=100)
    axes = figure.add_axes((0, 0, 1, 1))
    _draw_house(axes, house, catalogue, set(), set(), 3)
    axes.set_xlim(-PLAN_MARGIN, house.width + PLAN_MARGIN)
    axes.set_ylim(-PLAN_MARGIN, house.depth + PLAN_MARGIN)
    axes.set_axis_off()
    figure.savefig(out, dpi=100)
    pyplot.close(figure)


def render_top(episode: "Episode", catalogue: Catalogue, out: Path, shapes: ShapeLibrary) -> None:
    """A top-down plan: walls, furniture parts, objects in their colours, the plan's route, the instruction."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot
    from matplotlib.patches import Circle, Polygon

    house = episode_house(episode, catalogue)
    figure, axes = pyplot.subplots(figsize=(8, 8 * house.depth / house.width + 1.2))
    _draw_house(axes, house, catalogue, {r.name for r in episode.receptacles if r.opened}, set(episode.binding.values()), 4)
    for obj in episode.objects:
        colour = object_colour(catalogue.categories[obj.category].colour)
        axes.add_patch(Polygon(object_outline(shapes.shape(obj.category).hull_vertices, obj.position, obj.orientation),
                               closed=True, facecolor=colour, edgecolor="black", linewidth=0.4, zorder=3))
    about = instruction_objects(episode, catalogue)
    for obj in episode.objects:
        if obj.id in about:
            radius = max(shapes.shape(obj.category).half[:2]) + 0.08
            axes.add_patch(Circle(obj.position[:2], radius, fill=False, edgecolor=MARK, linewidth=1.6, zorder=4))
    stops = route(episode, house)
    axes.plot([s[0] for s in stops], [s[1] for s in stops], "-o", color=ROUTE, linewidth=1.5, markersize=4, zorder=4)
    for (x, y), (lx, ly, text) in zip(((s[0], s[1]) for s in stop_groups(stops)), stop_labels(stops, metres_per_point(house))):
        axes.annotate(text, (x, y), xytext=(lx, ly), textcoords="data", ha="center", va="center", fontsize=LABEL_POINTS,
                      color=ROUTE, zorder=5, arrowprops={"arrowstyle": "-", "color": ROUTE, "linewidth": 0.5})
    axes.set_xlim(-0.2, house.width + 0.2)
    axes.set_ylim(-0.2, house.depth + 0.2)
    axes.set_aspect("equal")
    axes.set_axis_off()
    caption = "\n".join(textwrap.wrap(f"\u201c{episode.instruction}\u201d", 90))
    plan = "\n".join(textwrap.wrap("plan: " + ", ".join(episode.plan), 110))
    plan += "\ncircled: the objects the instruction is about; in bold: the receptacles it names"
    axes.set_title(f"{episode.episode_id} - {house.house_id} - north up", fontsize=9)
    figure.text(0.5, 0.02, f"{caption}\n{plan}", ha="center", va="bottom", fontsize=9, wrap=True)
    figure.subplots_adjust(left=0.02, right=0.98, top=0.95, bottom=0.12)
    figure.savefig(out, dpi=110)
    pyplot.close(figure)


def ego_views(episode: "Episode", catalogue: Catalogue, at: str | None = None, size: int | tuple[int, int] = EGO_SIZE,
              shapes: ShapeLibrary | None = None) -> tuple[Frame, ...]:
    """The environment camera's views of the episode's start state, from `at` or the start pose: what env.views() gives there.

    The first is the env's RGB observation of that state at that size; `shapes` draws real meshes.
    """
    names = [r.name for r in episode.receptacles]
    if at is not None and at not in names:
        raise LangbenchError(f"--at: {at!r} is not a receptacle of {episode.house_id}; known: {', '.join(sorted(names))}")
    camera = HouseCamera(catalogue, size, shapes)
    try:
        camera.load(episode.receptacles, episode.objects)
        where: dict[str, str | None] = {obj.id: obj.receptacle for obj in episode.objects}
        opened = {r.name for r in episode.receptacles if r.opened}
        return camera.frames(START if at is None else at, where, opened)
    finally:
        camera.close()


def side_by_side(frames: tuple[Frame, ...]) -> np.ndarray:
    """Views in one picture, left to right in the order the agent gets them, VIEW_GAP white columns apart."""
    gap = np.full((frames[0].rgb.shape[0], VIEW_GAP, 3), 255, dtype=np.uint8)
    columns = [part for frame in frames for part in (gap, frame.rgb)][1:]
    return np.concatenate(columns, axis=1)


def ego_pixels(episode: "Episode", catalogue: Catalogue, at: str | None = None, size: int | tuple[int, int] = EGO_SIZE,
               shapes: ShapeLibrary | None = None) -> np.ndarray:
    """The picture `render --view ego` writes: `ego_views` side by side."""
    return side_by_side(ego_views(episode, catalogue, at, size, shapes))


def render_ego(episode: "Episode", catalogue: Catalogue, out: Path, shapes: ShapeLibrary | None, at: str | None = None,
               size: int = EGO_SIZE) -> tuple[str, ...]:
    """What the agent receives as one PNG: the env camera's views, `size` pixels square each, side by side; returns their labels."""
    from matplotlib import image

    frames = ego_views(episode, catalogue, at, size, shapes)
    image.imsave(out, side_by_side(frames))
    return tuple(frame.label for frame in frames)


def render_episode(episode: "Episode", catalogue: Catalogue, out: Path, view: View, at: str | None = None,
                   mesh_dir: Path | None = None, size: int | None = None) -> tuple[str, ...]:
    """Write one picture of an episode to `out` (PNG); `mesh_dir` draws the real meshes the episode was made with.

    `size` (ego only) is the side of each square view, EGO_SIZE by default. Returns the labels of the
    ego views drawn, left to right (none for the plan).
    """
    if view is View.TOP and at is not None:
        raise LangbenchError("--at only applies to --view ego")
    if view is View.TOP and size is not None:
        raise LangbenchError("--size only applies to --view ego")
    if not out.parent.is_dir():
        raise LangbenchError("--out: directory does not exist", out.parent)
    shapes = ShapeLibrary(catalogue, mesh_dir)
    ego_shapes = shapes if mesh_dir is not None else None  # without real meshes, the env's own primitives
    temporary = out.with_name(f".{out.stem}.tmp-{os.getpid()}{out.suffix}")
    try:
        labels: tuple[str, ...] = ()
        if view is View.TOP:
            render_top(episode, catalogue, temporary, shapes)
        else:
            labels = render_ego(episode, catalogue, temporary, ego_shapes, at, size or EGO_SIZE)
        os.replace(temporary, out)
        return labels
    except OSError as exc:
        raise LangbenchError(f"cannot write the picture ({exc.strerror})", out) from None
    finally:
        temporary.unlink(missing_ok=True)
