"""Convert the official LLaRP release's episode pickles into langbench split directories.

A release file is {"all_eps": [episode, ...], "idx_to_name": {int: str}, "all_transforms":
array (n, 4, 4)}; an episode refers to names and transforms by index. What each episode
becomes, and the conventions where the release has nothing to say (each written to the split's
llarp_import.json as well):
- objects: one per rigid object, id `{category}_{n}` in the release's order, on the receptacle
  its name_to_receptacle entry names; pose from its transform, turned from Habitat's y-up frame
  to langbench's z-up one: (x, y, z) -> (x, -z, y).
- receptacles: the catalogue's eleven, which every release scene has; their poses are in the
  ReplicaCAD scene files, not in the pickle, so position (0, 0, 0) and yaw 0 stand for "unknown"
  and size is the catalogue's. The fridge starts open when start_preds says opened_fridge.
- house_id: `replicacad/<scene name>`; no langbench house has that id, so --physics cannot
  re-settle these episodes and says so.
- goal: the release's goal tree in logic/ terms (llarp_goal). plan and subgoals: the optimal
  plan our planner finds for the imported start state and goal (llarp_plan). release_plan: the
  release's own plan, one skill per release step, nothing added; its length and ours are in
  episode_details.
- objects' categories: the release's object sets (data/llarp_object_sets.yaml).
- phrasing_index -1 and an empty seed: the release keeps neither template indices nor seeds.
- split: the release's multiple_objects file holds 3-object moves and its multiple_rearrangements
  file "all the X"; both are named by content (>= 3 placements: multiple_rearrangements; forall:
  multiple_objects), every other file by the dataset its name contains.
"""

from __future__ import annotations

import hashlib
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import orjson

from langbench import __version__
from langbench.domain import fact_text
from langbench.episodes import Episode, Manifest, ObjectState, ReceptacleState, write_manifest, write_shard
from langbench.episodes.schema import IMPORTED_DIGEST_PREFIX
from langbench.episodes.names import DEFAULT_SHARD_SIZE, imported_episode_id, shard_file_name
from langbench.episodes.symbolic import episode_goal, episode_symbols, goal_instances, initial_facts, type_members
from langbench.errors import LangbenchError
from langbench.files import earlier_output, output_directory
from langbench.importers.llarp_goal import GoalConverter, parse_call
from langbench.importers.llarp_names import ReleaseFormatError, asset_stem, config_category, receptacle, type_name
from langbench.importers.llarp_plan import optimal_plan, release_replay, release_skills
from langbench.importers.unpickle import safe_load
from langbench.logic import And, Exists, Expr, ForAll, Not, Or, to_json, to_pddl
from langbench.logic.expr import atoms
from langbench.episodes.splits import check_split_name
from langbench.resources import data_file
from langbench.scenes.geometry import matrix_quaternion
from langbench.world import Catalogue, load_catalogue

REPORT = "llarp_import.json"
# Keywords of release file names -> langbench split (data/splits.yaml), tried in order.
NAME_KEYWORDS = (
    ("new_scenes", "new_scenes"), ("rephras", "rephrasing"), ("referring", "referring_expressions"),
    ("spatial", "spatial_relationships"), ("context", "context"), ("irrelevant", "irrelevant_text"),
    ("novel", "novel_objects"), ("conditional", "conditional_instructions"), ("train", "train"),
)
_HABITAT_TO_LANGBENCH = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


@dataclass(frozen=True)
class ImportedSplit:
    split: str
    directory: Path
    episodes: int
    mapped_by: str  # "content" or "file name" or "--split"
    release_steps: int  # skills in the release's plans, summed over the episodes
    plan_steps: int  # skills in ours
    shortened: int  # episodes whose plan is shorter than the release's, replayed with its implicit navs and opens


@dataclass(frozen=True)
class FailedFile:
    path: Path
    error: LangbenchError


def _pose(transform: np.ndarray) -> tuple[tuple[float, float, float], tuple[float, float, float, float]]:
    matrix = np.asarray(transform, dtype=float)
    if matrix.shape != (4, 4):
        raise ReleaseFormatError(f"a transform of shape {matrix.shape}, not 4x4")
    if not np.isfinite(matrix).all():
        raise ReleaseFormatError("a transform holds NaN or infinity: no pose to give the object")
    position = _HABITAT_TO_LANGBENCH @ matrix[:3, 3]
    rotation = _HABITAT_TO_LANGBENCH @ matrix[:3, :3] @ _HABITAT_TO_LANGBENCH.T
    return tuple(round(float(v), 4) + 0.0 for v in position), matrix_quaternion(rotation)  # type: ignore[return-value]


def read_release(path: Path) -> dict[str, Any]:
    data = safe_load(path)
    if not isinstance(data, dict) or not {"all_eps", "idx_to_name", "all_transforms"} <= set(data):
        raise ReleaseFormatError("expected a dict with all_eps, idx_to_name and all_transforms", path)
    return data


def _objects(raw: dict[str, Any], names: dict[int, str], transforms: np.ndarray) -> tuple[list[ObjectState], dict[str, str]]:
    """The episode's objects, and each release instance name mapped to its langbench object id."""
    resting = {names[int(obj)]: names[int(place)] for obj, place in raw["name_to_receptacle"]}
    seen_config: Counter[str] = Counter()
    numbering: Counter[str] = Counter()
    objects, ids = [], {}
    for config_index, transform_index in raw["rigid_objs"]:
        config = names[int(config_index)]
        category = config_category(config)
        if category is None:
            raise ReleaseFormatError(f"asset {asset_stem(config)!r} is not in the release's object sets (llarp_object_sets.yaml)")
        instance = f"{asset_stem(config)}_:{seen_config[config]:04d}"
        seen_config[config] += 1
        place = receptacle(resting.get(instance, ""))
        if place is None:
            raise ReleaseFormatError(f"object {instance} rests on {resting.get(instance)!r}, not a langbench receptacle")
        numbering[category] += 1
        object_id = f"{category}_{numbering[category]}"
        position, orientation = _pose(transforms[int(transform_index)])
        objects.append(ObjectState(id=object_id, category=category, receptacle=place, position=position, orientation=orientation))
        ids[instance] = object_id
    return objects, ids


def _receptacles(catalogue: Catalogue, start: list[str]) -> list[ReceptacleState]:
    opened = {name for name in catalogue.receptacles if catalogue.receptacles[name].default_open}
    for fact in start:
        predicate, arguments = parse_call(fact)
        target = receptacle(arguments[0]) if arguments else None
        if predicate not in ("opened_fridge", "closed_fridge") or target is None:
            raise ReleaseFormatError(f"start_preds fact {fact!r} has no langbench counterpart")
        (opened.add if predicate == "opened_fridge" else opened.discard)(target)
    return [
        ReceptacleState(name=name, kind=spec.kind.value, position=(0.0, 0.0, 0.0), yaw=0.0, size=spec.size, opened=name in opened)
        for name, spec in catalogue.receptacles.items()
    ]


def _binding(entities: dict[str, str], catalogue: Catalogue) -> dict[str, str]:
    binding = {}
    for key, value in entities.items():
        mapped = receptacle(value) or type_name(value)
        if mapped not in catalogue.receptacles and mapped not in catalogue.supertypes:
            raise ReleaseFormatError(f"sampled_entities.{key} = {value!r} is not a catalogue entity")
        binding[key] = mapped
    return binding


def placements(goal: Expr) -> int:
    return sum(1 for atom in atoms(goal) if atom.predicate in ("on_top", "inside"))


def family(goal: Expr) -> str:
    """A family name for an imported goal, read off its shape (the release keeps no template names)."""
    def has(kind: type, node: Expr) -> bool:
        if isinstance(node, kind):
            return True
        if isinstance(node, (And, Or)):
            return any(has(kind, child) for child in node.children)
        if isinstance(node, Not):
            return has(kind, node.child)
        return isinstance(node, (Exists, ForAll)) and has(kind, node.body)

    if has(ForAll, goal):
        return "release_all_of_type"
    if has(Or, goal):
        return "release_conditional"
    if has(Not, goal):
        return "release_removal"
    count = placements(goal)
    if count:
        return f"release_move_{count}"
    return "release_container" if any(a.predicate in ("opened", "closed") for a in atoms(goal)) else "release_other"


def convert_episode(raw: dict[str, Any], names: dict[int, str], transforms: np.ndarray, catalogue: Catalogue,
                    index: int) -> tuple[Episode, dict[str, Any]]:
    """One release episode as a langbench Episode (split and id still to assign: a placeholder of the same form holds
    their place), and what the report keeps about it."""
    objects, ids = _objects(raw, names, transforms)
    start = [str(fact) for fact in raw.get("start_preds") or []]
    receptacles = _receptacles(catalogue, start)
    containers = frozenset(r.name for r in receptacles if r.kind == "container")
    goal = GoalConverter(ids, containers, frozenset(catalogue.supertypes)).convert(raw["goal_preds"])
    for field in ("instruction", "scene_id"):
        if not isinstance(raw[field], str):
            raise ReleaseFormatError(f"{field} is {type(raw[field]).__name__}, not a string")
    scene = Path(raw["scene_id"]).name.removesuffix(".scene_instance.json")
    episode = Episode(
        episode_id=imported_episode_id("release", index), split="release", family=family(goal), phrasing_index=-1,
        instruction=raw["instruction"], binding=_binding(dict(raw.get("sampled_entities") or {}), catalogue),
        goal=to_json(goal), goal_pddl=to_pddl(goal), house_id=f"replicacad/{scene}",
        receptacles=receptacles, objects=objects, plan=[], subgoals=[], seed=[],
    )
    initial, symbols = initial_facts(episode), episode_symbols(episode)
    goal_places = frozenset(atom.args[0] for atom in atoms(goal) if atom.predicate == "robot_at")
    episode.release_plan = list(release_skills(raw.get("subgoals") or [], start, ids, symbols.object_category,
                                               {obj.id: obj.receptacle for obj in objects}, goal_places))
    members = type_members(episode, catalogue)
    episode.goal_instances = goal_instances(goal, members)
    result = optimal_plan(goal, initial, symbols, members)
    if not result.skills:
        raise ReleaseFormatError(f"our planner finds no plan for the goal ({result.verdict.value})")
    episode.plan = list(result.skills)
    episode.subgoals = [[fact_text(fact) for fact in step] for step in result.subgoals]
    replayed = release_replay(episode.release_plan, initial, symbols)
    detail = {"release_episode_id": str(raw.get("episode_id")),
              "instruct_id": str(raw.get("instruct_id")), "scene_id": str(raw["scene_id"]),
              "release_plan_length": len(episode.release_plan), "release_replayed_length": len(replayed.skills),
              "plan_length": len(episode.plan)}
    return episode, detail


def classify(path: Path, goals: list[Expr]) -> tuple[str, str]:
    """(split, how): 3-object moves and 'all the X' by content, everything else by the file's name."""
    if goals and 2 * sum(placements(goal) >= 3 for goal in goals) > len(goals):
        return "multiple_rearrangements", "content"
    if goals and 2 * sum(family(goal) == "release_all_of_type" for goal in goals) > len(goals):
        return "multiple_objects", "content"
    stem = path.stem.lower()
    if "multiple" in stem:
        raise ReleaseFormatError("named multiple_* but holds neither 3-object moves nor 'all the X' goals; pass --split", path)
    for keyword, split in NAME_KEYWORDS:
        if keyword in stem:
            return split, "file name"
    raise ReleaseFormatError("cannot tell which dataset this file holds from its name; pass --split", path)


def _write_split(directory: Path, split: str, episodes: list[Episode], source: Path, mapped_by: str,
                 details: list[dict[str, Any]], catalogue_path: Path) -> None:
    """Write shards, manifest and report aside, then move them into `directory` (files.output_directory).

    Never a half-written split; an earlier import's files are replaced, nothing else is touched.
    """
    with output_directory(directory, "import-llarp") as staging:
        shards = [write_shard(staging / shard_file_name(split, start // DEFAULT_SHARD_SIZE), episodes[start:start + DEFAULT_SHARD_SIZE])
                  for start in range(0, len(episodes), DEFAULT_SHARD_SIZE)]
        digest = hashlib.sha256(source.read_bytes()).hexdigest()
        write_manifest(staging, Manifest(
            langbench_version=__version__, split=split, seed=0, episodes=len(episodes), shard_size=DEFAULT_SHARD_SIZE, shards=shards,
            template_digest=f"{IMPORTED_DIGEST_PREFIX}{digest}", catalogue_digest=hashlib.sha256(catalogue_path.read_bytes()).hexdigest(),
        ))
        report = {"source": source.name, "sha256": digest, "split": split, "mapped_by": mapped_by, "episodes": len(episodes),
                  "conventions": [" ".join(item.split()) for item in (__doc__ or "").split("\n- ")[1:]], "episode_details": details}
        (staging / REPORT).write_bytes(orjson.dumps(report, option=orjson.OPT_INDENT_2) + b"\n")


def _convert_file(path: Path, catalogue: Catalogue) -> list[tuple[Episode, dict[str, Any]]]:
    data = read_release(path)
    try:
        names = {int(key): str(value) for key, value in data["idx_to_name"].items()}
        transforms = np.asarray(data["all_transforms"])
        raw_episodes = list(data["all_eps"])
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise ReleaseFormatError(f"not the release's format ({type(exc).__name__}: {exc})", path) from None
    converted = []
    for index, raw in enumerate(raw_episodes):
        try:
            converted.append(convert_episode(raw, names, transforms, catalogue, index))
        except ReleaseFormatError as exc:
            raise ReleaseFormatError(exc.message, f"{path} episode {index}") from None
        except RecursionError:
            raise ReleaseFormatError("malformed episode (nested too deep to convert)", f"{path} episode {index}") from None
        except (KeyError, TypeError, ValueError, IndexError, AttributeError, OverflowError) as exc:
            raise ReleaseFormatError(f"malformed episode ({type(exc).__name__}: {str(exc)[:200]})", f"{path} episode {index}") from None
    return converted


def import_file(path: Path, out: Path, catalogue: Catalogue, catalogue_path: Path, split: str | None = None) -> ImportedSplit:
    """Convert one release file into `out/<split>/` (shards, manifest.json, llarp_import.json)."""
    converted = _convert_file(path, catalogue)
    name, how = (split, "--split") if split else classify(path, [episode_goal(e) for e, _ in converted])
    directory = out / name
    earlier_output(directory, "import-llarp")  # refuse someone's directory before converting anything more
    episodes, details = [], []
    for index, (episode, detail) in enumerate(converted):
        episode.split, episode.episode_id = name, imported_episode_id(name, index)
        episodes.append(episode)
        details.append({"episode_id": episode.episode_id, **detail})
    _write_split(directory, name, episodes, path, how, details, catalogue_path)
    return ImportedSplit(name, directory, len(episodes), how, sum(d["release_plan_length"] for d in details),
                         sum(d["plan_length"] for d in details),
                         sum(d["plan_length"] < d["release_replayed_length"] for d in details))


def import_llarp(files: list[Path], out: Path, split: str | None = None) -> tuple[list[ImportedSplit], list[FailedFile]]:
    """Import each release file on its own: the good ones are written, every failure is returned with its error."""
    if split is not None and len(files) != 1:
        raise ReleaseFormatError("--split names the dataset of one file; give one file with it")
    if split is not None:
        check_split_name(split, "--split")
    catalogue_path = data_file("catalogue.yaml")
    catalogue = load_catalogue(catalogue_path)
    imported: list[ImportedSplit] = []
    failed: list[FailedFile] = []
    for path in files:
        try:
            imported.append(import_file(path, out, catalogue, catalogue_path, split))
        except LangbenchError as exc:
            failed.append(FailedFile(path, exc))
    return imported, failed
