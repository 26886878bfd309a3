"""The report's HTML: the index (leaderboard, charts, failure shares, a filterable episode list) and one page per episode.

The pages are Jinja2 templates in report/templates/, rendered with autoescape on for every template, so the
text a run brings (instructions, replies, agent names, run directories, ids) is escaped by construction and
no value reaches a page unescaped unless a template says so. StrictUndefined makes a misspelt name an error,
not an empty cell. This module gathers what each template shows; the templates hold the HTML.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from jinja2 import Environment, PackageLoader, StrictUndefined

from langbench.domain import DOMAIN
from langbench.runs.scores import TITLES, TOTAL, Evaluation, aggregates, evaluation_splits
from langbench.runs.floors import PROBES, Floor
from langbench.runs.trajectory import FailureLabel, RequestRecord, TrajectoryRecord
from langbench.report.figures import Panel
from langbench.report.paper import COLUMNS, PAPER_ROWS


def _fixed(value: float, places: int) -> str:
    """The templates' `|fixed(n)`: a number with n decimal places, as the pages have always printed them."""
    return f"{value:.{places}f}"


# autoescape on for every template whatever its name (not only *.html), so no page can be rendered unescaped
TEMPLATES = Environment(loader=PackageLoader("langbench.report", "templates"), autoescape=True, undefined=StrictUndefined,
                        trim_blocks=True, lstrip_blocks=True, keep_trailing_newline=True)
TEMPLATES.filters["fixed"] = _fixed


@dataclass(frozen=True)
class FloorCell:
    percent: float
    note: str  # which probe reached it ("ignores ..."), or over how many splits an aggregate's mean is taken


@dataclass(frozen=True)
class PaperCell:
    success: float
    spread: float | None
    efficiency: float | None


@dataclass(frozen=True)
class Board:
    """The leaderboard's rows: ours (each cell a split summary, or None), the floors, the paper's."""

    titles: list[str]
    ours: list[tuple[str, list[dict[str, Any] | None]]]
    floors: list[tuple[str, list[FloorCell | None]]]
    paper: list[tuple[str, list[PaperCell | None]]]
    budget: int


@dataclass(frozen=True)
class Shares:
    """One run's failure shares: the labels used, then per split the % of its episodes failed with each (None: none)."""

    run: str
    labels: list[str]
    rows: list[tuple[str, list[float | None]]]


@dataclass(frozen=True)
class Said:
    """One message of a conversation, with the request that produced it when it is the model's."""

    role: str
    text: str
    request: RequestRecord | None


def floor_label(harder: bool) -> str:
    return "reachable without the split's skill" + (" (--harder)" if harder else "")


def _floor_cell(floors: dict[str, Floor], members: tuple[str, ...] | list[str]) -> FloorCell | None:
    """The best probe's success on one split (with what it ignores), or the mean over an aggregate's splits present."""
    present = [floors[s] for s in members if s in floors]
    if not present:
        return None
    if len(members) == 1:
        return FloorCell(100 * present[0].success_rate, f"ignores {PROBES[present[0].probe][0]}")
    return FloorCell(100 * sum(f.success_rate for f in present) / len(present), f"mean of {len(present)}")


def _board(runs: list[tuple[str, Evaluation]], splits: list[str], floors: dict[bool, dict[str, Floor]] | None) -> Board:
    columns = [TOTAL, *aggregates(), *splits]
    ours = [(name, [evaluation.aggregate(c) for c in (TOTAL, *aggregates())]
             + [evaluation.splits[s].to_json() if s in evaluation.splits else None for s in splits]) for name, evaluation in runs]
    groups = {TOTAL: evaluation_splits(), **aggregates()}
    floor_rows = [(floor_label(harder), [_floor_cell(by_split, groups[c]) for c in (TOTAL, *aggregates())]
                   + [_floor_cell(by_split, [s]) for s in splits]) for harder, by_split in (floors or {}).items()]
    paper = []
    for row in PAPER_ROWS:
        cells: list[PaperCell | None] = []
        for column in columns:
            i = COLUMNS.index(column) if column in COLUMNS else None
            cells.append(None if i is None else PaperCell(row.success[i], row.spread[i] if row.spread else None,
                                                          row.efficiency[i] if row.efficiency else None))
        paper.append((row.method, cells))
    return Board([TITLES.get(c, c.replace("_", " ")) for c in columns], ours, floor_rows, paper, DOMAIN.budget)


def leaderboard(runs: list[tuple[str, Evaluation]], splits: list[str], floors: dict[bool, dict[str, Floor]] | None = None) -> str:
    """Our runs (success % and efficiency with standard errors), each variant's floors, then the paper's rows (success ± std over seeds)."""
    return TEMPLATES.get_template("leaderboard.html.j2").render(board=_board(runs, splits, floors))


def _shares(runs: list[tuple[str, Evaluation]], splits: list[str]) -> list[Shares]:
    """Per run and split, the share of the split's episodes that failed with each label."""
    labels = [label.value for label in FailureLabel]
    blocks = []
    for name, evaluation in runs:
        counts = {s: evaluation.splits[s].failures() for s in splits if s in evaluation.splits}
        used = [label for label in labels if any(label in c for c in counts.values())]
        rows = [(s, [100 * c[label] / evaluation.splits[s].episodes if c.get(label) else None for label in used]) for s, c in counts.items()]
        blocks.append(Shares(name, used, rows))
    return blocks


def _choices(rows: list[tuple[str, str, TrajectoryRecord]]) -> list[tuple[str, list[str]]]:
    """The values the episode list can be filtered by, in the order they first appear."""
    return [("run", list(dict.fromkeys(run for run, _, _ in rows))), ("split", list(dict.fromkeys(r.split for _, _, r in rows))),
            ("outcome", ["success", "failure"]),
            ("label", [label.value for label in FailureLabel if any(r.label is label for _, _, r in rows)])]


def index_page(runs: list[tuple[str, Evaluation]], splits: list[str], floors: dict[bool, dict[str, Floor]],
               rows: list[tuple[str, str, TrajectoryRecord]]) -> str:
    """SITE/index.html: the leaderboard, a chart per split, the failure shares and every run's episodes (run name, link, record)."""
    return TEMPLATES.get_template("index.html.j2").render(
        title="langbench report", runs=[name for name, _ in runs], splits=splits, board=_board(runs, splits, floors),
        shares=_shares(runs, splits), choices=_choices(rows), episodes=rows)


def _conversation(record: TrajectoryRecord) -> list[Said] | None:
    """The record's messages, each of the model's beside the request that produced it; None when the agent was no language model."""
    if record.messages is None:
        return None
    replies = iter(record.requests or [])
    return [Said(m.role, m.text(), next(replies, None) if m.role == "assistant" else None) for m in record.messages]


def episode_page(run: str, record: TrajectoryRecord, panels: list[Panel], system_prompt: str | None, index_link: str) -> str:
    """One episode of one run: instruction, outcome and label, the two routes, the goal's facts, the steps, the conversation."""
    return TEMPLATES.get_template("episode.html.j2").render(
        title=f"{record.episode_id} - {run}", run=run, record=record, panels=panels, system_prompt=system_prompt,
        conversation=_conversation(record), index_link=index_link)
