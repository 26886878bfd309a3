"""Read the few fields stats needs from shard lines, skipping schema validation: the fast path.

`langbench validate` does the full pydantic check. Stats needs six fields of a line whose bulk
is object poses, so it slices them out of the raw bytes: shards are written with sorted keys
(`encode_shard`), so the fields come in a known order. Any line that does not look like that is
parsed whole with orjson instead, so the scan is never the only way to read a line. Both paths
give the same facts as the pydantic model (tests/stats), and bench/stats.py measures all three.
Shards are inflated with ISA-L (`isal`, in episodes.shards), about four times faster than zlib on the same bytes.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import orjson

from langbench.episodes import Episode, ShardInfo, read_shard
from langbench.episodes.shards import shard_lines
from langbench.errors import ShardError

_RECEPTACLE = re.compile(rb'"receptacle":"([^"\\]*)"')


@dataclass(frozen=True, slots=True)
class EpisodeFacts:
    """The fields of one episode that statistics read."""

    instruction: str
    family: str
    plan_length: int
    object_receptacles: list[str]  # per object, the receptacle it rests on or in
    binding_values: list[str]
    goal_instances: int | None = None  # "all the X" goals: how many X the scene holds


def _typed(value: Any, kind: type, field: str) -> Any:
    if not isinstance(value, kind):
        raise TypeError(f"{field} is {type(value).__name__}, expected {kind.__name__}")
    return value


def _strings(values: list[Any], field: str) -> list[str]:
    return [_typed(value, str, field) for value in values]


def _facts(record: dict[str, Any]) -> EpisodeFacts:
    """The facts of a parsed line, each field's type checked: a string plan is not a plan of nine skills."""
    objects = _typed(record["objects"], list, "objects")
    return EpisodeFacts(
        _typed(record["instruction"], str, "instruction"),
        _typed(record["family"], str, "family"),
        len(_strings(_typed(record["plan"], list, "plan"), "plan[]")),
        _strings([_typed(obj, dict, "objects[]")["receptacle"] for obj in objects], "objects[].receptacle"),
        _strings(list(_typed(record["binding"], dict, "binding").values()), "binding[]"),
        _instances(record.get("goal_instances")),
    )


def _instances(value: Any) -> int | None:
    if value is not None and (not isinstance(value, int) or isinstance(value, bool)):
        raise TypeError(f"goal_instances is {type(value).__name__}, expected int")
    return value


def scan_facts(line: bytes) -> EpisodeFacts | None:
    """The facts sliced out of a sorted-key line, or None when the line is not laid out that way."""
    if not line.startswith(b'{"binding":{'):
        return None
    binding_end = line.find(b"}", 12) + 1
    at_family = line.find(b',"family":', binding_end)
    at_goal = line.find(b',"goal":', at_family)
    at_instruction = line.find(b',"instruction":', binding_end)
    at_objects = line.find(b',"objects":[', at_instruction)
    at_plan = line.rfind(b',"plan":[')  # searched from the end: the objects in between are most of the line
    at_phrasing = line.rfind(b'],"phrasing_index":', at_objects, at_plan)
    plan_end = line.find(b"]", at_plan)
    if min(binding_end, at_family, at_goal, at_instruction, at_objects, at_phrasing, at_plan, plan_end) <= 0 or at_goal > at_instruction:
        return None
    at_instances = line.find(b',"goal_instances":', at_goal, at_instruction)
    try:
        binding = orjson.loads(line[11:binding_end])
        family = orjson.loads(line[at_family + 10:at_goal])
        instruction = orjson.loads(line[at_instruction + 15:at_objects])
        instances = orjson.loads(line[at_instances + 18:line.find(b",", at_instances + 18)]) if at_instances > 0 else None
    except orjson.JSONDecodeError:
        return None
    if instances is not None and (not isinstance(instances, int) or isinstance(instances, bool)):
        return None
    if not isinstance(binding, dict) or not isinstance(instruction, str) or not isinstance(family, str) or not all(isinstance(v, str) for v in binding.values()):
        return None
    plan = line[at_plan + 9:plan_end]
    receptacles = list(map(bytes.decode, _RECEPTACLE.findall(line, at_objects, at_phrasing)))
    if plan and not (plan.startswith(b'"') and plan.endswith(b'"')):
        return None  # not a list of strings: the full parse says what is wrong
    if line.count(b'"category":', at_objects, at_phrasing) != len(receptacles):
        return None  # an object whose receptacle is not a plain string
    return EpisodeFacts(instruction, family, plan.count(b'","') + 1 if plan else 0, receptacles, list(binding.values()), instances)


def fast_facts(path: Path, expected: ShardInfo | None = None) -> Iterator[EpisodeFacts]:
    """Stream the shard's lines (ISA-L inflate, memory bounded by one line), then a scan or orjson per line.

    With `expected` (the shard's manifest entry) its sha256 is checked first and its episode count after.
    """
    for number, line in enumerate(shard_lines(path, expected), start=1):
        facts = scan_facts(line.rstrip(b"\n"))
        if facts is not None:
            yield facts
            continue
        try:
            yield _facts(orjson.loads(line))
        except orjson.JSONDecodeError as exc:
            raise ShardError(f"not valid JSON ({exc})", f"{path}:{number}") from None
        except (KeyError, TypeError, AttributeError) as exc:
            raise ShardError(f"missing or malformed field ({type(exc).__name__}: {exc})", f"{path}:{number}") from None


def episode_facts(episode: Episode) -> EpisodeFacts:
    """The facts of a parsed episode (an exported Parquet row, or the validated baseline)."""
    return EpisodeFacts(episode.instruction, episode.family, len(episode.plan), [obj.receptacle for obj in episode.objects],
                        list(episode.binding.values()), episode.goal_instances)


def validated_facts(path: Path, expected: ShardInfo | None = None) -> Iterator[EpisodeFacts]:
    """The same facts through the pydantic Episode model: the baseline bench/stats.py measures against."""
    return map(episode_facts, read_shard(path, expected))
