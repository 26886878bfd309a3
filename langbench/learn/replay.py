"""The stored optimal plans replayed through the environment: (what the agent perceives, expert skill) as arrays.

Each step is recorded as the agent would perceive it at that point (its symbolic view, its memory, its
action mask, the instruction and the feedback line) with the plan's skill as the label. The texts are
kept as strings (indices into `Steps.texts`) so that the cache does not depend on a run's vocabulary.
Every shard's steps are cached once on disk, written atomically, so a second run on the same data, any
seed or episode count, reads arrays instead of replaying. A cache file is keyed by the shard's sha256
(checked against the shard on every run, cached or not), the package version and the observation
encoder's layout, and holds a digest of its arrays and its key: a file edited, truncated or put under
another key is refused by name. Refused, not rebuilt: the steps are the labels a policy learns, so a
changed file is a fact to see (the cache is shared by every run) rather than to paper over; deleting
it is the one-word fix, and the next run replays the shard again.

With `detours`, each stored plan is replayed a second time with detours before every navigation it
makes empty-handed: first to one, two or three other receptacles (open ones, drawn with the episode
id's crc32 as the seed), then on as the plan goes. Every step is labelled with the plan's next skill,
so at each wrong receptacle the label is the plan's navigation. The plans alone never show a
receptacle without the object the instruction names, the state a policy is in after a wrong guess of
where an unnamed object is; the detours show it, and what the plan does from there.
"""

from __future__ import annotations

import hashlib
import io
import re
import zipfile
import zlib
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from multiprocessing import get_context
from pathlib import Path

import numpy as np
import orjson

from langbench import __version__
from langbench.env.actions import Action, SkillKind, build_actions
from langbench.env.env import LanguageRearrangementEnv
from langbench.env.wrappers import ObservationEncoder, Vocabulary
from langbench.episodes import Episode
from langbench.episodes.shards import listed_shards, verified_bytes
from langbench.episodes.reader import exported_manifest, read_episodes
from langbench.errors import LangbenchError, ShardError
from langbench.files import atomic_write
from langbench.world import Catalogue, load_catalogue

CACHE_FORMAT = 3  # 2: a digest in every file, the encoder in the key; 3: detours look into closed containers too
MOST_DETOURS = 3  # wrong receptacles visited before one of a plan's empty-handed navigations
DIGEST = "digest"  # the member of a step file that holds the sha256 of the others and of its key
VIEW_KEYS = ("location", "holding", "visible", "opened", "left", "right", "visited", "last_action")


@dataclass
class Steps:
    """Observation/label pairs: per step the episode number, text indices, view arrays, action mask and label."""

    episode: np.ndarray
    instruction: np.ndarray
    feedback: np.ndarray
    view: dict[str, np.ndarray]
    mask: np.ndarray
    label: np.ndarray
    texts: list[str]

    def __len__(self) -> int:
        return len(self.label)

    def rows(self, keep: np.ndarray) -> "Steps":
        return Steps(self.episode[keep], self.instruction[keep], self.feedback[keep], {k: v[keep] for k, v in self.view.items()},
                     self.mask[keep], self.label[keep], self.texts)

    @classmethod
    def concat(cls, parts: Sequence["Steps"]) -> "Steps":
        """One Steps of several, their text tables merged."""
        table: dict[str, int] = {}
        instructions, feedbacks = [], []
        for part in parts:
            remap = np.array([table.setdefault(text, len(table)) for text in part.texts], np.int32)
            instructions.append(remap[part.instruction] if len(part) else part.instruction)
            feedbacks.append(remap[part.feedback] if len(part) else part.feedback)
        return cls(np.concatenate([p.episode for p in parts]), np.concatenate(instructions), np.concatenate(feedbacks),
                   {k: np.concatenate([p.view[k] for p in parts]) for k in VIEW_KEYS}, np.concatenate([p.mask for p in parts]),
                   np.concatenate([p.label for p in parts]), list(table))

    def save(self, path: Path, key: str = "") -> None:
        """Write aside, then rename (files.atomic_write): a step file is whole or absent, with the digest of its arrays and `key`."""
        arrays = dict(episode=self.episode, instruction=self.instruction, feedback=self.feedback, mask=self.mask,
                      label=self.label, texts=np.frombuffer(orjson.dumps(self.texts), np.uint8), **{f"view_{k}": v for k, v in self.view.items()})
        buffer = io.BytesIO()
        np.savez(buffer, **arrays, **{DIGEST: np.frombuffer(steps_digest(arrays, key).encode(), np.uint8)})
        atomic_write(path, buffer.getvalue())

    @classmethod
    def load(cls, path: Path, key: str = "") -> "Steps":
        """The steps of a file `save` wrote under `key`; LangbenchError naming it when it is damaged, edited or another key's."""
        try:
            with np.load(path, allow_pickle=False) as data:
                arrays = {name: data[name] for name in data.files}
        except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
            said = str(exc).splitlines()[:1]
            raise LangbenchError(f"not a whole step file ({': '.join([type(exc).__name__, *said])})", path) from None
        digest = arrays.pop(DIGEST, np.zeros(0, np.uint8)).tobytes().decode("ascii", "replace")
        if digest != steps_digest(arrays, key):
            raise LangbenchError("its digest does not match its steps or its key: the file was edited, damaged or written for "
                                 "another shard", path)
        return cls(arrays["episode"], arrays["instruction"], arrays["feedback"], {k: arrays[f"view_{k}"] for k in VIEW_KEYS},
                   arrays["mask"], arrays["label"], orjson.loads(arrays["texts"].tobytes()))


def steps_digest(arrays: dict[str, np.ndarray], key: str) -> str:
    """sha256 over a step file's key and each array's name, dtype, shape and bytes, in name order."""
    digest = hashlib.sha256(key.encode())
    for name in sorted(arrays):
        array = np.ascontiguousarray(arrays[name])
        digest.update(f"\0{name}\0{array.dtype.str}\0{array.shape}\0".encode())
        digest.update(array.tobytes())
    return digest.hexdigest()


def encoder_digest(encoder: ObservationEncoder) -> str:
    """sha256 of what fixes a step's arrays: each view's shape and dtype, the action names, the receptacle and category order."""
    layout = {"views": {key: [list(encoder.space[key].shape), str(encoder.space[key].dtype)] for key in VIEW_KEYS},
              "actions": [action.name for action in encoder.actions], "receptacles": list(encoder.observer.receptacle_index),
              "categories": list(encoder.observer.category_index)}
    return hashlib.sha256(orjson.dumps(layout, option=orjson.OPT_SORT_KEYS)).hexdigest()


class StepRecorder:
    """Collects steps one at a time (replay, DAgger's learner rollouts) into Steps."""

    def __init__(self) -> None:
        self.table: dict[str, int] = {}
        self.columns: dict[str, list[object]] = {key: [] for key in ("episode", "instruction", "feedback", "mask", "label", *VIEW_KEYS)}

    def add(self, episode: int, observation: dict, view: dict, mask: np.ndarray, label: int) -> None:
        columns = self.columns
        columns["episode"].append(episode)
        columns["instruction"].append(self.table.setdefault(observation["instruction"], len(self.table)))
        columns["feedback"].append(self.table.setdefault(observation["feedback"], len(self.table)))
        columns["mask"].append(mask)
        columns["label"].append(label)
        for key in VIEW_KEYS:
            columns[key].append(view[key])

    def steps(self, encoder: ObservationEncoder) -> Steps:
        columns = self.columns
        space = encoder.space
        view = {key: np.array(columns[key], dtype=np.int16 if key in ("location", "holding", "left", "right", "last_action") else space[key].dtype)
                for key in VIEW_KEYS}
        if not columns["label"]:
            view = {key: np.zeros((0, *space[key].shape), view[key].dtype) for key in VIEW_KEYS}
        return Steps(np.array(columns["episode"], np.int32), np.array(columns["instruction"], np.int32), np.array(columns["feedback"], np.int32),
                     view, np.array(columns["mask"], bool).reshape(-1, len(encoder.actions)), np.array(columns["label"], np.int16), list(self.table))


def detoured(plan: Sequence[str], episode_id: str, actions: Mapping[str, Action], looks: Mapping[str, bool]) -> list[tuple[str, str]]:
    """The plan as (skill taken, skill taught) pairs: before each empty-handed navigation, looks at other receptacles.

    `looks` names the receptacles a detour may visit, each with whether looking needs opening its door
    first (a closed container: nav then open, left open); detour_targets leaves out every receptacle the
    plan or the goal acts on, so the plan still reaches the goal after its detours.
    """
    rng = np.random.default_rng(zlib.crc32(episode_id.encode("utf-8")))
    out, holding, here = [], False, ""
    for skill in plan:
        action = actions.get(skill)  # None: not a skill of the action space, which the replay refuses by name
        if action is not None and action.kind is SkillKind.NAV and not holding:
            others = [name for name in looks if name not in (action.argument, here)]
            chosen = rng.choice(len(others), size=min(len(others), int(rng.integers(1, MOST_DETOURS + 1))), replace=False)
            for name in (others[int(i)] for i in chosen):
                out.append((f"nav({name})", skill))
                if looks[name]:
                    out.append((f"open({name})", skill))
                    looks = {**looks, name: False}  # open from now on
        out.append((skill, skill))
        if action is not None:
            holding = action.kind is SkillKind.PICK or (holding and action.kind is not SkillKind.PLACE)
            here = action.argument if action.kind is SkillKind.NAV else here
    return out


def detour_targets(episode: Episode, actions: Mapping[str, Action], catalogue: Catalogue) -> dict[str, bool]:
    """The receptacles a detour may look at, each with whether its door is shut at the start: every one the plan and the goal leave alone."""
    touched = {actions[skill].argument for skill in episode.plan if skill in actions}
    shut = {receptacle.name: catalogue.receptacles[receptacle.name].opens and not receptacle.opened for receptacle in episode.receptacles}
    named = set(re.findall(r"[a-z0-9_]+", episode.goal_pddl))
    return {name: closed for name, closed in sorted(shut.items()) if name not in touched | named}


def replay_episodes(episodes: Sequence[Episode], first: int, catalogue: Catalogue, detours: bool = False) -> Steps:
    """Each stored plan replayed step by step (the env privileged only here, to read the plan); episodes numbered from `first`."""
    env = LanguageRearrangementEnv(episodes, privileged=True, catalogue=catalogue)
    env.cache_size = 1
    encoder = ObservationEncoder(catalogue, Vocabulary(()))
    index = {name: i for i, name in enumerate(env.action_names)}
    parsed = {action.name: action for action in build_actions(catalogue)}
    recorder = StepRecorder()
    for number in range(len(episodes)):
        observation, info = env.reset(options={"episode_index": number})
        encoder.reset()
        success = False
        if detours:
            skills = detoured(info["plan"], info["episode_id"], parsed, detour_targets(episodes[number], parsed, catalogue))
        else:
            skills = [(skill, skill) for skill in info["plan"]]
        for position, (skill, taught) in enumerate(skills, start=1):
            if skill not in index:
                raise ShardError(f"stored plan step {position} is {skill!r}, not a skill of the action space", info["episode_id"])
            action = index[skill]
            recorder.add(first + number, observation, encoder.view(observation), encoder.action_mask(observation), index[taught])
            observation, _, _, _, step = env.step(action)
            encoder.record(action)
            success = step["success"]
        if not success:
            raise ShardError("the stored plan does not reach the goal in the environment", info["episode_id"])
    return recorder.steps(encoder)


def _replay_shard(path: Path, first: int, target: Path, key: str, detours: bool) -> int:
    """Worker: replay one shard into its cache file; returns the episodes replayed."""
    episodes = list(read_episodes(path))
    replay_episodes(episodes, first, load_catalogue(), detours).save(target, key)
    return len(episodes)


def _cached(target: Path, key: str) -> Steps:
    try:
        return Steps.load(target, key)
    except LangbenchError as exc:
        raise LangbenchError(f"{exc.message}; delete it and the next run replays that shard", exc.where) from None


def replayed_steps(split: Path, episodes: int | None, cache: Path, workers: int = 1,
                   on_progress: Callable[[int, int], None] | None = None, detours: bool = False) -> Steps:
    """The steps of the split's first `episodes` episodes (all when None), replaying only shards not cached yet.

    With `detours`, then each plan again with its detours (module docstring), numbered after the plain episodes.
    """
    shards = listed_shards(split, True, exported_manifest(split))
    available = sum(entry.episodes for _, entry in shards if entry is not None)
    wanted = available if episodes is None else episodes
    if wanted > available:
        raise LangbenchError(f"--episodes {wanted}: the train split holds {available} episodes", split)
    try:
        cache.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise LangbenchError(f"cannot create the step cache ({exc.strerror})", cache) from None
    encoder = encoder_digest(ObservationEncoder(load_catalogue(), Vocabulary(())))
    plan: list[tuple[Path, int, Path, str, bool]] = []
    for variant in (False, True) if detours else (False,):
        first = 0
        for path, entry in shards:
            assert entry is not None
            if first >= wanted:
                break
            if not variant:
                verified_bytes(path, entry)  # cached or not: the steps stand for these bytes
            detour = f"-detours{MOST_DETOURS}" if variant else ""
            key = f"{entry.sha256} {__version__} {CACHE_FORMAT} {encoder}{detour}"
            name = f"v{__version__}-f{CACHE_FORMAT}-{entry.sha256[:24]}-e{encoder[:12]}{detour}.npz"
            plan.append((path, first, cache / name, key, variant))
            first += entry.episodes
    missing = [item for item in plan if not item[2].exists()]
    sizes = {path: entry.episodes for path, entry in shards if entry is not None}
    total = wanted * (2 if detours else 1)
    done = sum(min(wanted, f + sizes[p]) - f for p, f, t, _, _ in plan if t.exists())
    if on_progress:
        on_progress(done, total)
    if missing:
        pool = ProcessPoolExecutor(max(1, min(workers, len(missing))), mp_context=get_context("spawn")) if workers > 1 else None
        try:
            for count in (pool.map if pool else map)(_replay_shard, *zip(*missing)):
                done += count
                if on_progress:
                    on_progress(min(done, total), total)
        finally:
            if pool:
                pool.shutdown(cancel_futures=True)
    parts = []
    for variant in (False, True) if detours else (False,):
        steps = Steps.concat([_cached(target, key) for _, _, target, key, v in plan if v == variant])
        steps = steps.rows(steps.episode < wanted)
        steps.episode += wanted if variant else 0
        parts.append(steps)
    return Steps.concat(parts)
