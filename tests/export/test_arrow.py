"""The Arrow form of an episode: goal trees and plans survive the trip to columns and back."""

from __future__ import annotations

from pathlib import Path

import pyarrow as pa
import pytest
from hypothesis import given
from hypothesis import strategies as st

from langbench.episodes import read_shard
from langbench.errors import ShardError
from langbench.episodes.arrow import EPISODE_SCHEMA, episode_row, episodes_table, goal_nodes, nodes_goal, row_episode
from langbench.logic import Atom, Expr
from tests.strategies import goal_trees

ATOMS = st.builds(lambda p, a: Atom(p, a), st.sampled_from(["on_top", "inside", "closed"]),
                  st.lists(st.sampled_from(["?x", "apple_1", "sink", "fridge"]), min_size=1, max_size=2).map(tuple))


@given(goal_trees(ATOMS, max_leaves=8, variables=st.sampled_from(["?x", "?y"]),
                  exists_types=st.sampled_from(["apple", "fruit"]), forall_types=st.sampled_from(["fruit"])))
def test_goal_trees_round_trip_through_the_node_list(goal: Expr) -> None:
    nodes = goal_nodes(goal)
    assert nodes_goal(nodes) == goal
    assert all(child > index for index, node in enumerate(nodes) for child in node["children"] or ())  # preorder


def test_a_node_list_that_is_not_a_tree_is_refused() -> None:
    atom = {"op": "atom", "predicate": "closed", "args": ["fridge"], "var": None, "type": None, "children": None}
    shared = {"op": "and", "predicate": None, "args": None, "var": None, "type": None, "children": [1, 1]}
    with pytest.raises(ShardError, match="reached twice"):
        nodes_goal([shared, atom])
    with pytest.raises(ShardError, match="outside the tree"):
        nodes_goal([atom, atom])
    with pytest.raises(ShardError, match="unknown op"):
        nodes_goal([{**atom, "op": "xor"}])


def test_generated_episodes_round_trip_and_match_the_declared_schema(source_root: Path) -> None:
    episodes = [e for shard in sorted(source_root.glob("*/*.jsonl.gz")) for e in read_shard(shard)]
    table = episodes_table(episodes)
    assert table.schema.equals(EPISODE_SCHEMA) and table.num_rows == len(episodes)
    assert [row_episode(row) for row in table.to_pylist()] == episodes
    first = table.slice(0, 1).to_pylist()[0]
    assert [f"{step['skill']}({step['target']})" for step in first["plan"]] == episodes[0].plan


def test_a_seed_beyond_int64_is_refused_not_wrapped(source_root: Path) -> None:
    episode = next(read_shard(next(source_root.glob("train/*.jsonl.gz"))))
    with pytest.raises(ShardError, match="64-bit"):
        episode_row(episode.model_copy(update={"seed": [2**64, 0]}))
    assert pa.types.is_int64(EPISODE_SCHEMA.field("seed").type.value_type)
