"""The human-readable form of `langbench stats`: one compact table, or with --detail one block per split."""

from __future__ import annotations

from typing import Any

from langbench.episodes.splits import split_order

SHOWN = 8  # entries of a top list printed on one line
MIX_SHOWN = 3  # task types named in the compact table's mix column
COLUMNS = (("split", "<24"), ("episodes", ">8"), ("unique", ">8"), ("words", ">6"), ("tokens", ">6"), ("plan", ">5"), ("objects", ">7"))


def ordered(splits: dict[str, Any]) -> list[str]:
    """Split names in data/splits.yaml's order (evaluate's too), any others after them alphabetically."""
    order = split_order()
    return [name for name in order if name in splits] + sorted(name for name in splits if name not in order)


def _one_line(value: Any) -> str:
    if isinstance(value, list):
        return ", ".join(f"{word} {n}" for word, n in value[:SHOWN])
    if isinstance(value, dict):
        return ", ".join(f"{key}: {_one_line(inner) if isinstance(inner, dict) else inner}" for key, inner in value.items())
    return str(value)


def _mix(shares: dict[str, float]) -> str:
    shown = [f"{kind} {100 * share:.0f}%" for kind, share in list(shares.items())[:MIX_SHOWN]]
    return " ".join(shown) + (" ..." if len(shares) > MIX_SHOWN else "")


def table_lines(result: dict[str, Any]) -> list[str]:
    """One row per split: size, unique instructions, mean words, tokens, plan length and objects, the top task types."""
    header = " ".join(f"{name:{spec}}" for name, spec in COLUMNS) + "  task types"
    lines = [header]
    for split in ordered(result["splits"]):
        fields = result["splits"][split]
        values = (split, fields["episodes"], fields["unique_instructions"], f"{fields['words_mean']:.1f}", f"{fields['tokens_mean']:.1f}",
                  f"{fields['plan_mean']:.1f}", f"{fields['objects_mean']:.1f}")
        lines.append(" ".join(f"{value:{spec}}" for value, (_, spec) in zip(values, COLUMNS)) + f"  {_mix(fields['type_shares'])}")
        if "instance_shares" in fields:  # "all the X": the share of episodes whose goal covers 1, 2, ... objects
            shares = ", ".join(f"{count} {100 * share:.0f}%" for count, share in fields["instance_shares"].items())
            lines.append(f"{'':<24} all-X episodes by instances: {shares}")
    return lines


def summary_lines(result: dict[str, Any]) -> list[str]:
    """Every field of every split, one block per split (`stats --detail`)."""
    lines = []
    for split in ordered(result["splits"]):
        lines.append(f"[{split}]")
        lines.extend(f"  {key:<22} {_one_line(value)}" for key, value in result["splits"][split].items())
    return lines
