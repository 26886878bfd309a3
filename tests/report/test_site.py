"""`langbench report`: the site's HTML parsed; every link and picture resolves; one page per episode; the directory rule."""

from __future__ import annotations

import json
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import urlparse

import pytest
from click.testing import CliRunner

from langbench.cli import cli
from langbench.runs.runlog import read_records


class Links(HTMLParser):
    """Every href and src of a page, the rows of its episode table, and its text."""

    def __init__(self) -> None:
        super().__init__()
        self.targets: list[str] = []
        self.rows: list[dict[str, str]] = []
        self.text: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        values = dict(attrs)
        for key in ("href", "src"):
            if values.get(key):
                self.targets.append(values[key])  # type: ignore[arg-type]
        if tag == "tr" and "data-split" in values:
            self.rows.append({k: v or "" for k, v in values.items()})

    def handle_data(self, data: str) -> None:
        self.text.append(data)


def parse(path: Path) -> Links:
    links = Links()
    links.feed(path.read_text(encoding="utf-8"))
    return links


@pytest.fixture(scope="module")
def site(runs: dict[str, Path], tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("site") / "site"
    result = CliRunner().invoke(cli, ["report", *map(str, runs.values()), "--out", str(out)], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return out


def test_every_link_and_picture_resolves_and_every_episode_has_a_page(site: Path, runs: dict[str, Path]) -> None:
    records = {name: read_records(directory) for name, directory in runs.items()}
    pages = sorted(site.glob("episodes/*/*/*.html"))
    assert len(pages) == sum(map(len, records.values()))
    index = parse(site / "index.html")
    assert len(index.rows) == len(pages)
    for page in [site / "index.html", *pages]:
        for target in parse(page).targets:
            assert not urlparse(target).scheme, (page, target)  # nothing from a server or the web
            assert (page.parent / target).resolve().is_file(), (page, target)
    linked = {(site / target).resolve() for target in index.targets if target.startswith("episodes/")}
    assert linked == {page.resolve() for page in pages}
    assert sum(target.startswith("charts/") for target in index.targets) == 1  # one split, one chart


def test_the_index_rows_and_pages_say_what_the_records_say(site: Path, runs: dict[str, Path]) -> None:
    index = parse(site / "index.html")
    explorer = read_records(runs["explorer"])
    rows = [row for row in index.rows if row["data-run"].startswith("explorer")]
    assert sorted(r["data-outcome"] for r in rows) == sorted("success" if r.success else "failure" for r in explorer)
    assert sorted(r["data-label"] for r in rows) == sorted(r.label.value if r.label else "" for r in explorer)
    text = " ".join(index.text)
    assert "paper: LLaRP" in text and "ZS-ChatGPT" in text and "Why episodes failed" in text
    failed = next((r for r in read_records(runs["llm"]) if not r.success), None)
    assert failed is not None and failed.label is not None
    page = " ".join(parse(next(site.glob(f"episodes/r3/train/{failed.episode_id}.html"))).text)
    assert failed.instruction in page and failed.label.value in page and (failed.explanation or "") in page
    assert "Conversation" in page and "You control a household robot" in page  # the system prompt, rendered from run.json
    solved = next(r for r in read_records(runs["oracle"]))
    oracle_file = site / "episodes" / "r2" / "train" / f"{solved.episode_id}.html"
    oracle_page, oracle_text = oracle_file.read_text(), " ".join(parse(oracle_file).text)
    assert "the optimal plan" in oracle_text and "the agent's route" in oracle_text and oracle_page.count("<svg") == 2
    assert "Conversation" not in oracle_page


def test_a_directory_the_report_did_not_write_is_refused_and_a_users_file_is_kept(site: Path, runs: dict[str, Path], tmp_path: Path) -> None:
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("keep me")
    refused = CliRunner().invoke(cli, ["report", str(runs["oracle"]), "--out", str(foreign)])
    assert refused.exit_code == 2 and len(refused.output.strip().splitlines()) == 1 and (foreign / "notes.txt").read_text() == "keep me"
    again = tmp_path / "again"
    assert CliRunner().invoke(cli, ["report", str(runs["oracle"]), "--out", str(again)]).exit_code == 0
    assert CliRunner().invoke(cli, ["report", str(runs["explorer"]), "--out", str(again)]).exit_code == 0  # a report replaces a report
    assert "explorer" in (again / "index.html").read_text() and not list(tmp_path.glob(".again*"))
    (again / "episodes" / "added.html").write_text("mine")
    assert CliRunner().invoke(cli, ["report", str(runs["oracle"]), "--out", str(again)]).exit_code == 0
    assert (again / "episodes" / "added.html").read_text() == "mine"  # a rerun replaces its own files only
    listed = json.loads((again / "report.json").read_text())["files"]
    present = {p.relative_to(again).as_posix() for p in again.rglob("*") if p.is_file()}
    assert "index.html" in listed and present == {*listed, "report.json", ".langbench-output.json", "episodes/added.html"}


def test_a_run_directory_without_run_json_is_one_line(tmp_path: Path) -> None:
    (tmp_path / "empty").mkdir()
    result = CliRunner().invoke(cli, ["report", str(tmp_path / "empty"), "--out", str(tmp_path / "site")])
    assert result.exit_code == 2 and "no run.json" in result.output and len(result.output.strip().splitlines()) == 1


def test_the_leaderboard_shows_clean_success_and_the_floor_of_the_same_episodes(site: Path, runs: dict[str, Path], small_train: Path) -> None:
    from langbench.env.dataset import load_episodes
    from langbench.runs.floors import split_floor

    text = " ".join(parse(site / "index.html").text)
    played = {r.episode_id for r in read_records(runs["explorer"])}
    floor = split_floor("train", [e for e in sorted(load_episodes(small_train), key=lambda e: e.episode_id) if e.episode_id in played])
    assert "reachable without the split's skill" in text and "(--harder)" not in text and "1 - steps/32 for a success" in text
    assert f"{100 * floor.success_rate:.1f} ignores the whole instruction" in " ".join(text.split())
    explorer = [r for r in read_records(runs["explorer"])]
    clean = 100 * sum(r.success and not r.disturbed for r in explorer) / len(explorer)
    assert f"clean {clean:.1f}" in text


def test_the_floor_rows_per_variant_and_their_aggregate_means() -> None:
    from langbench.runs.scores import Evaluation
    from langbench.runs.floors import Floor
    from langbench.report.pages import leaderboard

    floors = {harder: {"spatial_relationships": Floor("spatial_relationships", harder, {"blind_left": 0.5, "blind_right": 0.4}),
                       "context": Floor("context", harder, {"sweep": 0.0 if harder else 0.3})} for harder in (False, True)}
    html = leaderboard([("run", Evaluation())], ["context", "spatial_relationships"], floors)
    rows = [row for row in html.split("<tr") if row.startswith(' class="floor"')]
    assert len(rows) == 2 and "(--harder)" in rows[1] and "(--harder)" not in rows[0]
    cells = [cell.split("<")[0] for cell in rows[0].split("<td>")[1:]]
    # Total and Paraphrastic Robustness: the mean over the two splits present; Behavior Generalization has none of them
    assert cells == ["40.0", "40.0", "-", "30.0", "50.0"], cells
    assert "ignores the direction (prefers left)" in rows[0] and "ignores the object words" in rows[1]
