"""Every page of the report escapes what a run brings: an instruction, a model's reply, an agent's name and a run directory
holding markup, quotes and ampersands show as text on every page that shows them, and never reach the HTML raw."""

from __future__ import annotations

import json
from html.parser import HTMLParser
from pathlib import Path

from click.testing import CliRunner

from langbench.cli import cli
from langbench.runs.llm.loopback import ChatServer
from langbench.runs.runlog import TRAJECTORIES
from langbench.report.runs import load_run
from tests.report.conftest import evaluate

INSTRUCTION = 'Put the <script>alert("instruction & more")</script> away.'
REPLY = '<script>alert("reply & more")</script>\nSTOP'
MODEL = '<script>alert("agent & more")</script>'
DIRECTORY = 'run <i title="a&b">'
RAW = ('alert("', "& more", '<i title="a&b">', "<script>alert")  # what the unescaped text would put into the HTML


class Page(HTMLParser):
    """A page's start tags, their attribute values, and its text (character references decoded)."""

    def __init__(self, path: Path) -> None:
        super().__init__(convert_charrefs=True)
        self.tags: list[str] = []
        self.attributes: list[str] = []
        self.text: list[str] = []
        self.raw = path.read_text(encoding="utf-8")
        self.feed(self.raw)
        self.close()

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.append(tag)
        self.attributes += [value or "" for _, value in attrs]

    def handle_data(self, data: str) -> None:
        self.text.append(data)


def hostile_run(data: Path, log: Path) -> Path:
    """A language-model run named with markup, quotes and ampersands, replying so, whose records' instructions are so."""
    with ChatServer(lambda body: REPLY) as server:
        evaluate(data, log, "--agent", "llm", "--model", MODEL, "--base-url", server.url, "--protocol", "plan", "--retry-delay", "0.01",
                 "--max-episodes", "4")
    records = [json.loads(line) for line in (log / TRAJECTORIES).read_text().splitlines()]
    for record in records:
        record["instruction"] = INSTRUCTION
    (log / TRAJECTORIES).write_text("".join(json.dumps(record) + "\n" for record in records))
    return log


def test_run_text_is_escaped_on_every_page_and_never_raw(small_train: Path, tmp_path: Path) -> None:
    run = hostile_run(small_train, tmp_path / DIRECTORY)
    site = tmp_path / "site"
    result = CliRunner().invoke(cli, ["report", str(run), "--out", str(site), "--data", str(small_train)], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    name = load_run(run).name
    assert name.startswith(f"{MODEL} ({DIRECTORY}")
    index = Page(site / "index.html")
    episodes = [Page(path) for path in sorted(site.glob("episodes/r1/*/*.html"))]
    assert episodes and len(episodes) == len((run / TRAJECTORIES).read_text().splitlines())
    for page in [index, *episodes]:
        assert not [raw for raw in RAW if raw in page.raw]
        text = "".join(page.text)
        assert name in text and INSTRUCTION in text
        assert page.tags.count("script") == (1 if page is index else 0) and "i" not in page.tags  # only the index's filter
    assert index.attributes.count(name) == len(episodes) + 1  # each row's data-run and the run filter's option, quotes and all
    said = sum(m["role"] == "assistant" for line in (run / TRAJECTORIES).read_text().splitlines() for m in json.loads(line)["messages"])
    assert said > 0 and sum("".join(page.text).count(REPLY) for page in episodes) == said  # each reply, newline kept, on its page


def test_no_page_is_built_past_the_templates_autoescape() -> None:
    """No module of report/ escapes by hand or marks text safe, and no template turns autoescape off or says |safe."""
    import ast

    import langbench.report

    package = Path(langbench.report.__file__).parent
    for module in package.glob("*.py"):
        tree = ast.parse(module.read_text(encoding="utf-8"))
        imported = {(node.module, alias.name) for node in ast.walk(tree) if isinstance(node, ast.ImportFrom) for alias in node.names}
        assert not imported & {("html", "escape"), ("markupsafe", "escape"), ("markupsafe", "Markup"), ("jinja2", "Markup")}, module
    templates = sorted((package / "templates").glob("*.html.j2"))
    assert templates
    for template in templates:
        text = template.read_text(encoding="utf-8")
        assert "|safe" not in text.replace(" ", "") and "autoescape" not in text, template
