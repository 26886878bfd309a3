"""`langbench report`: a static site over evaluation runs, built aside and moved into place.

SITE/index.html holds the leaderboard, a chart per split, the failure shares and the filterable
episode list; SITE/episodes/rK/<split>/<episode>.html one page per episode of run K; SITE/houses and
SITE/charts the pictures; SITE/report.json lists every file the report wrote. Each split's floor, what
the probes that ignore the split's skill reach (runs/floors.py), is computed here over the very episodes the
runs played, in each variant they were played in: a floors file made elsewhere could hold other episodes. SITE is written by
`files.output_directory`, the rule every command with a directory output follows: a rerun replaces
exactly the files an earlier report wrote, and a directory holding anything else is refused.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from langbench import __version__
from langbench.env.dataset import EpisodeStore
from langbench.runs.scores import evaluation_splits, separate_splits
from langbench.runs.llm.frames import CAMERA_NOTE_FOR, Observation
from langbench.runs.llm.prompt import Prompt
from langbench.episodes import Episode
from langbench.errors import LangbenchError
from langbench.episodes.reader import dataset_splits
from langbench.files import earlier_output, inside, output_directory
from langbench.report.figures import AGENT_COLOUR, PLAN_COLOUR, object_marks, route_panel, split_chart
from langbench.runs.floors import Floor, split_floor
from langbench.report.pages import episode_page, floor_label, index_page
from langbench.report.runs import Run, load_run
from langbench.scenes.geometry import ShapeLibrary
from langbench.scenes.house import House, house_by_id
from langbench.scenes.render import render_house
from langbench.world import Catalogue, load_catalogue

MANIFEST = "report.json"


@dataclass(frozen=True)
class Site:
    """What a report wrote."""

    directory: Path
    runs: int
    episodes: int
    files: int


def write_report(run_dirs: Sequence[Path], out: Path, data: Path | None = None, on_episode: Callable[[], None] | None = None) -> Site:
    """Write the site for these runs to `out`; `data` overrides the dataset each run.json names."""
    runs = [load_run(directory) for directory in run_dirs]
    earlier_output(out, "report")  # refuse someone's directory before any work
    catalogue = load_catalogue()
    episodes = _episodes(runs, data)
    with output_directory(out, "report") as staging:
        files = _build(staging, runs, episodes, catalogue, on_episode)
        (staging / MANIFEST).write_text(json.dumps({"langbench_report": __version__, "files": sorted(files)}, indent=1) + "\n")
    return Site(out, len(runs), sum(len(run.records) for run in runs), len(files) + 1)


def _episodes(runs: list[Run], data: Path | None) -> dict[tuple[str, str], Episode]:
    """The episodes the runs played, read from the dataset each run names (or `data`)."""
    wanted: dict[Path, dict[str, set[str]]] = {}
    for run in runs:
        root = data or Path(run.spec.data)
        if not root.is_dir():
            raise LangbenchError(f"the dataset of this run is not at {root}: give --data DIR", run.directory)
        for record in run.records:
            wanted.setdefault(root, {}).setdefault(record.split, set()).add(record.episode_id)
    found: dict[tuple[str, str], Episode] = {}
    for root, splits in wanted.items():
        directories = dataset_splits(root)
        for split, ids in splits.items():
            if split not in directories:
                raise LangbenchError(f"the dataset holds no split {split!r}: give --data DIR", root)
            episodes = EpisodeStore([directories[split]]).find(ids)
            missing = sorted(ids - episodes.keys())
            if missing:
                raise LangbenchError(f"split {split!r} holds no episode {missing[0]}: the run was made over other data; give --data DIR", root)
            found.update({(split, episode_id): episode for episode_id, episode in episodes.items()})
    return found


def _floors(runs: list[Run], episodes: dict[tuple[str, str], Episode], catalogue: Catalogue) -> dict[bool, dict[str, Floor]]:
    """Per variant the runs were played in (standard first), each split's floor over the episodes they played."""
    played: dict[bool, dict[str, set[str]]] = {}
    for run in runs:
        variant = played.setdefault(run.spec.harder, {})
        for record in run.records:
            variant.setdefault(record.split, set()).add(record.episode_id)
    return {harder: {split: split_floor(split, [episodes[(split, i)] for i in sorted(ids)], harder, catalogue=catalogue)
                     for split, ids in sorted(played[harder].items())} for harder in sorted(played)}


def _houses(house_ids: set[str], catalogue: Catalogue, site: Path) -> dict[str, House]:
    """The houses the episodes were made in, each built alone and drawn once into SITE/houses."""
    houses = {}
    for house_id in sorted(house_ids):
        house = house_by_id(house_id, catalogue)
        if house is None:
            raise LangbenchError(f"house {house_id!r} is not in the house library")
        render_house(house, catalogue, inside(site, f"houses/{house_id}.png"))
        houses[house_id] = house
    return houses


def _build(site: Path, runs: list[Run], episodes: dict[tuple[str, str], Episode], catalogue: Catalogue,
           on_episode: Callable[[], None] | None) -> list[str]:
    """Every file of the site under `site`; returns their paths relative to it."""
    files: list[str] = []
    for folder in ("houses", "charts", "episodes"):
        (site / folder).mkdir(parents=True)
    evaluations = [(run.name, run.evaluation()) for run in runs]
    present = {split for _, evaluation in evaluations for split in evaluation.splits}
    order = [*separate_splits(), *evaluation_splits()]
    splits = [s for s in order if s in present] + sorted(present - set(order))
    floors = _floors(runs, episodes, catalogue)
    for split in splits:
        rates = [(name, e.splits[split].success_rate, e.splits[split].success_se) for name, e in evaluations if split in e.splits]
        lines = [(floor_label(harder), by_split[split].success_rate) for harder, by_split in floors.items() if split in by_split]
        split_chart(split, rates, inside(site, f"charts/{split}.png"), lines)
        files.append(f"charts/{split}.png")
    houses = _houses({episode.house_id for episode in episodes.values()}, catalogue, site)
    files += [f"houses/{house_id}.png" for house_id in sorted(houses)]
    shapes = ShapeLibrary(catalogue)
    rows = []
    for number, run in enumerate(runs, start=1):
        model = run.spec.model
        template = model.prompt_template if model is not None else None
        camera = CAMERA_NOTE_FOR[Observation((model.observation if model is not None else None) or Observation.TEXT.value)]
        for record in run.records:
            episode = episodes[(record.split, record.episode_id)]
            house = houses[episode.house_id]
            link = f"episodes/r{number}/{record.split}/{record.episode_id}.html"
            background = f"../../../houses/{house.house_id}.png"
            marks = object_marks(episode, catalogue, shapes)
            panels = [route_panel(house, background, marks, episode.plan, "the optimal plan", PLAN_COLOUR),
                      route_panel(house, background, marks, [s.skill for s in record.steps if s.valid], "the agent's route", AGENT_COLOUR)]
            system = (Prompt(template).messages(episode, catalogue, camera)[0]["content"]
                      if template and record.messages is not None else None)
            target = inside(site, link)
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_text(episode_page(run.name, record, panels, system, "../../../index.html"), encoding="utf-8")
            files.append(link)
            rows.append((run.name, link, record))
            if on_episode is not None:
                on_episode()
    (site / "index.html").write_text(index_page(evaluations, splits, floors, rows), encoding="utf-8")
    files.append("index.html")
    return files
