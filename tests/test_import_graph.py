"""The package's import graph between top-level subpackages has no cycle: every arrow runs one way."""

from __future__ import annotations

import ast
from pathlib import Path

import langbench

PACKAGE = Path(langbench.__file__).parent


def _module_of(path: Path) -> list[str]:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return parts[:-1] if parts[-1] == "__init__" else parts


def _imported(path: Path) -> set[str]:
    """Every langbench module `path` imports, relative imports resolved, at any depth of the file."""
    here = _module_of(path)
    package = here if path.name == "__init__.py" else here[:-1]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                found.add(".".join([*base, *([node.module] if node.module else [])]))
            elif node.module:
                found.add(node.module)
    return {name for name in found if name.split(".")[0] == "langbench"}


def subpackage_graph() -> dict[str, set[str]]:
    """Top-level subpackage (or module) -> the others it imports."""
    graph: dict[str, set[str]] = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        module = _module_of(path)
        if len(module) < 2:
            continue
        source = module[1]
        targets = {name.split(".")[1] for name in _imported(path) if name.count(".") >= 1}
        graph.setdefault(source, set()).update(targets - {source})
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of `graph` as a path that returns to its start, None when there is none."""
    state: dict[str, int] = {}  # 1 = on the current path, 2 = finished
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return path[path.index(nxt):] + [nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        path.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (found := visit(node)):
            return found
    return None


def test_the_graph_is_read():
    graph = subpackage_graph()
    assert "domain" in graph["planning"]  # the search takes its skills from the domain
    assert "episodes" in graph["validate"]


def test_the_cycle_finder_finds_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": {"c"}}) is None


def test_no_two_subpackages_import_each_other():
    assert _cycle(subpackage_graph()) is None


DATASET_LAYER = "episodes"  # the dataset package: schemas, file names, shards, the split table, readers of every format
ABOVE_THE_DATASET = ("pipeline", "env", "stats", "validate", "export")


def test_the_dataset_layer_sits_below_everything_that_makes_or_reads_datasets():
    graph = subpackage_graph()
    assert not graph[DATASET_LAYER] & set(ABOVE_THE_DATASET), graph[DATASET_LAYER]
    for package in ABOVE_THE_DATASET:
        assert DATASET_LAYER in graph[package], package


def test_readers_import_neither_the_generator_nor_the_exporter():
    """Split names, readers and Parquet live in the dataset layer, so no reader reaches up for them."""
    graph = subpackage_graph()
    assert "export" not in graph["env"]
    for reader in ("env", "stats", "export", "importers", "pddl", "learn", "report"):
        assert "pipeline" not in graph[reader], reader



def test_the_environment_imports_nothing_of_the_harness_that_plays_on_it():
    """env/ is the Gymnasium environment alone: the harness (runs/), the sandbox and the learners sit above it."""
    graph = subpackage_graph()
    assert not graph["env"] & {"runs", "sandbox", "learn", "report"}, graph["env"]
    assert "env" in graph["runs"] and "sandbox" in graph["runs"] and not graph["sandbox"] & {"runs", "env", "learn"}
