"""The human-readable form of `langbench stats`: one block per split, lists shortened to one line each."""

from __future__ import annotations

from typing import Any

SHOWN = 8  # entries of a top list printed on one line


def _one_line(value: Any) -> str:
    if isinstance(value, list):
        return ", ".join(f"{word} {n}" for word, n in value[:SHOWN])
    if isinstance(value, dict):
        return ", ".join(f"{key}: {_one_line(inner) if isinstance(inner, dict) else inner}" for key, inner in value.items())
    return str(value)


def summary_lines(result: dict[str, Any]) -> list[str]:
    lines = []
    for split, fields in result["splits"].items():
        lines.append(f"[{split}]")
        lines.extend(f"  {key:<22} {_one_line(value)}" for key, value in fields.items())
    return lines
