"""The report's pictures: a success bar chart per split (as the paper's Figure 3), and an episode's routes over its house.

The house is drawn once per house by the project's top-plan renderer (scenes/render.py, matplotlib);
each episode page lays its objects and the two routes, the stored optimal plan's and the agent's, over
that picture as inline SVG in the same metre coordinates, so a thousand episodes cost a few dozen
matplotlib pictures rather than a thousand. Here a route is data (Panel); templates/panel.html.j2 draws it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from langbench.episodes import Episode
from langbench.report.paper import PAPER_ROWS, COLUMNS
from langbench.scenes.geometry import ShapeLibrary
from langbench.scenes.house import House
from langbench.scenes.palette import object_colour
from langbench.scenes.render import (
    LABEL_POINTS, PLAN_MARGIN, instruction_objects, metres_per_point, object_outline, skill_route, stop_groups, stop_labels,
)
from langbench.world import Catalogue

OURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b")
PLAN_COLOUR, AGENT_COLOUR = "#2b8a3e", "#d6336c"


def split_chart(split: str, runs: list[tuple[str, float, float]], out: Path, floors: Sequence[tuple[str, float]] = ()) -> None:
    """Success % of each run on one split with its standard error, and the paper's methods in grey beside them.

    `floors`: (label, rate) of what an agent reaches without the split's skill (runs/floors.py), drawn as
    vertical dashed lines: a bar that ends left of one shows nothing of the skill.
    """
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot

    paper = [(row.method, row.success_of(split)) for row in PAPER_ROWS] if split in COLUMNS else []
    names = [name for name, _, _ in runs] + [f"paper: {method}" for method, _ in paper]
    values = [100 * rate for _, rate, _ in runs] + [value for _, value in paper]
    errors = [100 * se for _, _, se in runs] + [0.0] * len(paper)
    colours = [OURS[i % len(OURS)] for i in range(len(runs))] + ["#b0b0b0"] * len(paper)
    figure, axes = pyplot.subplots(figsize=(4.2, 0.22 * len(names) + 0.8))
    positions = list(range(len(names)))[::-1]
    axes.barh(positions, values, xerr=errors, color=colours, capsize=2)
    axes.set_yticks(positions, names, fontsize=6)
    for (label, rate), style in zip(floors, ("--", ":")):
        axes.axvline(100 * rate, color="#444444", linestyle=style, linewidth=1, label=label)
    if floors:
        axes.legend(fontsize=5, loc="lower right", frameon=False)
    axes.set_xlim(0, 100)
    axes.set_xlabel("success (%)", fontsize=7, labelpad=1)
    axes.set_title(split.replace("_", " "), fontsize=9)
    axes.tick_params(axis="x", labelsize=7)
    figure.subplots_adjust(left=0.42, right=0.97, top=1 - 0.3 / (0.22 * len(names) + 0.8), bottom=0.45 / (0.22 * len(names) + 0.8))
    figure.savefig(out, dpi=80)
    pyplot.close(figure)


def _points(points: list[tuple[float, float]]) -> str:
    return " ".join(f"{x:.3f},{-y:.3f}" for x, y in points)


@dataclass(frozen=True)
class Mark:
    """One object at its start pose: its outline as SVG points (metres, y negated), and a ring when the instruction is about it."""

    id: str
    points: str
    fill: str
    ring: tuple[float, float, float] | None  # centre x, centre y (SVG), radius


@dataclass(frozen=True)
class Stop:
    x: float  # SVG coordinates: metres, y negated
    y: float
    name: str


@dataclass(frozen=True)
class Label:
    """A route label ("1,3") at (x, y), joined by a line to its stop at (stop_x, stop_y); SVG coordinates."""

    stop_x: float
    stop_y: float
    x: float
    y: float
    text: str


@dataclass(frozen=True)
class Panel:
    """One route over the house picture, as templates/panel.html.j2 draws it: the view box, objects, route, stops and labels."""

    title: str
    colour: str
    left: float
    top: float
    width: float
    depth: float
    background: str
    marks: list[Mark]
    route: str  # SVG points of the polyline through the stops
    stops: list[Stop]
    labels: list[Label]
    label_size: float


def object_marks(episode: Episode, catalogue: Catalogue, shapes: ShapeLibrary) -> list[Mark]:
    """The episode's objects at their start poses, those the instruction is about ringed."""
    marks = []
    about = instruction_objects(episode, catalogue)
    for obj in episode.objects:
        shape = shapes.shape(obj.category)
        outline = [(float(x), float(y)) for x, y in object_outline(shape.hull_vertices, obj.position, obj.orientation)]
        fill = "#%02x%02x%02x" % tuple(int(255 * c) for c in object_colour(catalogue.categories[obj.category].colour)[:3])
        ring = (obj.position[0], -obj.position[1], max(shape.half[:2]) + 0.08) if obj.id in about else None
        marks.append(Mark(obj.id, _points(outline), fill, ring))
    return marks


def route_panel(house: House, background: str, marks: list[Mark], skills: list[str], title: str, colour: str) -> Panel:
    """One panel: the house picture, the objects (object_marks) and the route of `skills` with numbered stops, north up."""
    stops = skill_route(skills, house)
    scale = 2 * metres_per_point(house)  # labels twice the top plan's size: a panel is drawn at about half its width
    labels = [Label(x, -y, lx, -ly, text) for (x, y, _), (lx, ly, text) in zip(stop_groups(stops), stop_labels(stops, scale))]
    return Panel(title, colour, -PLAN_MARGIN, -house.depth - PLAN_MARGIN, house.width + 2 * PLAN_MARGIN, house.depth + 2 * PLAN_MARGIN,
                 background, marks, _points([(x, y) for x, y, _ in stops]), [Stop(x, -y, name) for x, y, name in stops], labels,
                 LABEL_POINTS * scale)
