"""The episode as an Arrow record: a declared schema, and the exact conversion both ways.

Every episode field gets a column of its own type, so Parquet readers (pandas, DuckDB, the
`datasets` library) can filter and aggregate without parsing JSON. Two fields need a choice:

- `goal` is a tree of unbounded depth (and/or/not/exists/forall over atoms), and Arrow types
  cannot be recursive. It is stored as a flat node list in preorder, root first, each node
  naming its children by index. Unlike a JSON string the list stays queryable ("episodes whose
  goal has a forall node", "predicates used") and keeps a fixed type any Parquet tool reads;
  `goal_pddl` beside it keeps the human-readable formula.
- `plan` steps are `skill(target)` strings; they become {skill, target} structs.

`row_episode(episode_row(e)) == e` for every episode (tests/export), so nothing is lost.
"""

from __future__ import annotations

from enum import Enum
from typing import Any

import pyarrow as pa

from langbench.episodes import Episode
from langbench.episodes.schema import SCHEMA_VERSION
from langbench.errors import ShardError
from langbench.logic import And, Atom, Exists, Expr, ForAll, Not, Or, from_json, to_json
from langbench.domain import parse_skill


class GoalOp(str, Enum):
    """The kind of one goal node (the `op` column of a goal node)."""

    ATOM = "atom"
    AND = "and"
    OR = "or"
    NOT = "not"
    EXISTS = "exists"
    FORALL = "forall"


_POINT = pa.list_(pa.float64(), 3)
GOAL_NODE = pa.struct([
    pa.field("op", pa.string(), nullable=False),
    pa.field("predicate", pa.string()),  # atoms only
    pa.field("args", pa.list_(pa.string())),  # atoms only: the arguments, variables start with '?'
    pa.field("var", pa.string()),  # quantifiers only
    pa.field("type", pa.string()),  # quantifiers only: the type the variable ranges over
    pa.field("children", pa.list_(pa.int32())),  # indices into the node list, in order
])
PLAN_STEP = pa.struct([pa.field("skill", pa.string(), nullable=False), pa.field("target", pa.string(), nullable=False)])
RECEPTACLE = pa.struct([
    pa.field("name", pa.string(), nullable=False),
    pa.field("kind", pa.string(), nullable=False),
    pa.field("position", _POINT, nullable=False),
    pa.field("yaw", pa.float64(), nullable=False),
    pa.field("size", _POINT, nullable=False),
    pa.field("opened", pa.bool_(), nullable=False),
])
OBJECT = pa.struct([
    pa.field("id", pa.string(), nullable=False),
    pa.field("category", pa.string(), nullable=False),
    pa.field("receptacle", pa.string(), nullable=False),
    pa.field("position", _POINT, nullable=False),
    pa.field("orientation", pa.list_(pa.float64(), 4), nullable=False),
])
BINDING = pa.struct([pa.field("placeholder", pa.string(), nullable=False), pa.field("value", pa.string(), nullable=False)])

EPISODE_SCHEMA = pa.schema(
    [
        pa.field("episode_id", pa.string(), nullable=False),
        pa.field("schema_version", pa.int32(), nullable=False),
        pa.field("split", pa.string(), nullable=False),
        pa.field("family", pa.string(), nullable=False),
        pa.field("phrasing_index", pa.int32(), nullable=False),
        pa.field("instruction", pa.string(), nullable=False),
        pa.field("binding", pa.list_(BINDING), nullable=False),
        pa.field("goal", pa.list_(GOAL_NODE), nullable=False),
        pa.field("goal_pddl", pa.string(), nullable=False),
        pa.field("house_id", pa.string(), nullable=False),
        pa.field("receptacles", pa.list_(RECEPTACLE), nullable=False),
        pa.field("objects", pa.list_(OBJECT), nullable=False),
        pa.field("plan", pa.list_(PLAN_STEP), nullable=False),
        pa.field("subgoals", pa.list_(pa.list_(pa.string())), nullable=False),
        pa.field("seed", pa.list_(pa.int64()), nullable=False),
        pa.field("goal_instances", pa.int32(), nullable=True),  # "all the X" goals only: how many X the scene holds
    ],
    metadata={"langbench.episode_schema_version": str(SCHEMA_VERSION)},
)
_INT64_MAX = 2**63 - 1


def goal_nodes(goal: Expr) -> list[dict[str, Any]]:
    """The goal tree as a preorder node list, root at index 0."""
    nodes: list[dict[str, Any]] = []

    def visit(expr: Expr) -> int:
        index = len(nodes)
        node: dict[str, Any] = {"op": None, "predicate": None, "args": None, "var": None, "type": None, "children": None}
        nodes.append(node)
        if isinstance(expr, Atom):
            node.update(op=GoalOp.ATOM.value, predicate=expr.predicate, args=list(expr.args))
            return index
        if isinstance(expr, (And, Or)):
            node["op"] = (GoalOp.AND if isinstance(expr, And) else GoalOp.OR).value
            children = list(expr.children)
        elif isinstance(expr, Not):
            node["op"], children = GoalOp.NOT.value, [expr.child]
        else:
            node.update(op=(GoalOp.EXISTS if isinstance(expr, Exists) else GoalOp.FORALL).value, var=expr.var, type=expr.type)
            children = [expr.body]
        node["children"] = [visit(child) for child in children]
        return index

    visit(goal)
    return nodes


def nodes_goal(nodes: list[dict[str, Any]]) -> Expr:
    """The inverse of goal_nodes; raises ShardError on a node list that is not a tree rooted at 0."""
    seen: set[int] = set()

    def build(index: int) -> Expr:
        if index in seen or not 0 <= index < len(nodes):
            raise ShardError(f"goal node {index} is out of range or reached twice")
        seen.add(index)
        node = nodes[index]
        children = [build(child) for child in node.get("children") or []]
        try:
            op = GoalOp(node["op"])
        except ValueError:
            raise ShardError(f"goal node {index}: unknown op {node['op']!r}") from None
        if op is GoalOp.ATOM:
            return Atom(node["predicate"], tuple(node["args"] or ()))
        if op in (GoalOp.AND, GoalOp.OR):
            return And(tuple(children)) if op is GoalOp.AND else Or(tuple(children))
        if len(children) != 1:
            raise ShardError(f"goal node {index}: {op.value} needs one child, has {len(children)}")
        if op is GoalOp.NOT:
            return Not(children[0])
        return (Exists if op is GoalOp.EXISTS else ForAll)(node["var"], node["type"], children[0])

    goal = build(0) if nodes else None
    if goal is None or len(seen) != len(nodes):
        raise ShardError("goal node list is empty or holds nodes outside the tree")
    return goal


def episode_row(episode: Episode) -> dict[str, Any]:
    """One episode as a dict matching EPISODE_SCHEMA."""
    if any(not 0 <= part <= _INT64_MAX for part in episode.seed):
        raise ShardError(f"{episode.episode_id}: a seed part does not fit a signed 64-bit Parquet integer")
    row = episode.model_dump(mode="python")
    row["binding"] = [{"placeholder": key, "value": value} for key, value in episode.binding.items()]
    row["goal"] = goal_nodes(from_json(episode.goal))
    row["plan"] = [_plan_step(episode.episode_id, step) for step in episode.plan]
    return row


def _plan_step(episode_id: str, step: str) -> dict[str, str]:
    try:
        skill, target = parse_skill(step)
    except ValueError:
        skill = target = ""
    if f"{skill}({target})" != step:
        raise ShardError(f"{episode_id}: plan step {step!r} is not skill(target)")
    return {"skill": skill, "target": target}


def row_episode(row: dict[str, Any]) -> Episode:
    """The episode a row (from pyarrow's to_pylist or the `datasets` library) holds."""
    record = dict(row)
    record["binding"] = {pair["placeholder"]: pair["value"] for pair in row["binding"]}
    record["goal"] = to_json(nodes_goal(list(row["goal"])))
    record["plan"] = [f"{step['skill']}({step['target']})" for step in row["plan"]]
    return Episode.model_validate(record)


def episodes_table(episodes: list[Episode]) -> pa.Table:
    return pa.Table.from_pylist([episode_row(episode) for episode in episodes], schema=EPISODE_SCHEMA)
