"""A malformed template file, broken at any line, gives one line of error naming file:line and the field."""

from __future__ import annotations

import re
import tempfile
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from langbench.errors import TemplateError
from langbench.resources import templates_dir
from langbench.templates import load_template_file

SOURCE = (templates_dir() / "train_two.yaml").read_text().splitlines()
FIELD_NAME = re.compile(r"^(YAML|templates(\.[^\s:]+)*): \S")
YAML_LINE_BREAK = re.compile("\r\n|[\n\r\x85\u2028\u2029]")  # YAML 1.1 counts a lone CR, NEL, LS and PS as line breaks too

noise = st.one_of(
    st.text(max_size=40),
    st.sampled_from(["-", ":", "  - family: x", "    goal: '(and'", "    phrasings: []", "  - {", "    placeholders: 3",
                     "      first: {type: fruit, hidden: maybe}", "\t", "    distinct: [[a]]", "    starts: [{object: first}]",
                     '      - "Put {nope} here."', "      - \"Bad {first:the}.\"", "    start_open: {x: 2}"]),
)


@st.composite
def broken(draw: st.DrawFn) -> list[str]:
    lines = list(SOURCE)
    for _ in range(draw(st.integers(1, 3))):
        index = draw(st.integers(0, len(lines)))
        action = draw(st.sampled_from(["delete", "insert", "replace", "indent", "truncate"]))
        if action == "delete" and index < len(lines):
            del lines[index]
        elif action == "insert":
            lines.insert(index, draw(noise))
        elif action == "replace" and index < len(lines):
            lines[index] = draw(noise)
        elif action == "indent" and index < len(lines):
            lines[index] = " " * draw(st.integers(0, 7)) + lines[index].lstrip()
        elif action == "truncate":
            lines = lines[:index]
    return lines


@settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(broken())
def test_malformed_file_gives_one_line_with_file_line_and_field(lines: list[str]) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "broken.yaml"
        text = "\n".join(lines) + "\n"
        path.write_text(text, encoding="utf-8", newline="")
        try:
            load_template_file(path)
        except TemplateError as error:
            message = str(error)
            assert "\n" not in message
            match = re.match(rf"^{re.escape(str(path))}:(\d+): (.*)$", message)
            assert match, message
            assert 1 <= int(match.group(1)) <= len(YAML_LINE_BREAK.split(text))  # lines as the YAML parser counts them
            assert FIELD_NAME.match(match.group(2)), message


def test_error_line_points_at_the_broken_phrasing(tmp_path: Path) -> None:
    lines = list(SOURCE)
    target = next(i for i, line in enumerate(lines) if "{first:a} and {second:a}" in line)
    lines[target] = lines[target].replace("{second:a}", "{secnd:a}")
    path = tmp_path / "t.yaml"
    path.write_text("\n".join(lines) + "\n")
    try:
        load_template_file(path)
    except TemplateError as error:
        assert str(error).startswith(f"{path}:{target + 1}: templates.0.phrasings.0: ")
    else:
        raise AssertionError("a phrasing naming an unknown placeholder must not load")
