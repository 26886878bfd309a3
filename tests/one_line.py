"""The shape every user error must have: the exit code (2 unless said), one line, no traceback, naming what it should."""

from __future__ import annotations

from click.testing import Result


def assert_one_line_error(result: Result, *needles: str, code: int = 2) -> str:
    """The one line of `result`'s output, after checking its exit code, that it is alone, and that it names each needle."""
    assert result.exit_code == code, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.output, result.output
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    return lines[0]
