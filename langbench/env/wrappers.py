"""Fixed-shape observations for RL libraries: token arrays for the text, arrays for the symbolic view, and action masks.

`TokenObservation` wraps the environment so that every observation is a Dict of numpy arrays
(stable-baselines3's MultiInputPolicy, RLlib, CleanRL read it as it is) and offers `action_masks()`
(sb3-contrib's MaskablePPO calls it). An observation holds only what the agent perceives plus its
own memory of the episode: `instruction` and `feedback` as word ids, `location`, `holding`,
`visible` (a count per category), `opened` (doors, `Door.UNKNOWN` away from them), `left`/`right`,
`visited` (the receptacles it has stood at) and `last_action` (its previous skill, or none).
The plan, goal and subgoals never enter it.

A mask rules out a skill only when what the agent sees proves it invalid: pick without the object in
view or with a full hand, place anywhere but where the robot stands or with an empty hand or at a
closed container, open and close anywhere but at a container whose door says they would fail.
Navigation and STOP stay allowed.
"""

from __future__ import annotations

import re
from collections import Counter
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from langbench.domain import HAND_EMPTY, START, SceneSymbols
from langbench.env.actions import SkillKind, build_actions
from langbench.env.observe import Door, Observer
from langbench.env.state import Failure, SkillState
from langbench.errors import LangbenchError
from langbench.world import Catalogue, load_catalogue

PAD, UNKNOWN = 0, 1
INSTRUCTION_LENGTH = 64
FEEDBACK_LENGTH = 64
_WORD = re.compile(r"[a-z0-9]+")


def words(text: str) -> list[str]:
    """The lower-cased words of a text, punctuation dropped."""
    return _WORD.findall(text.lower())


class Tokenizer(Protocol):
    """Turns a text into `length` token ids (PAD-filled) from a vocabulary of `size` ids."""

    size: int

    def encode(self, text: str, length: int) -> np.ndarray: ...


@dataclass(frozen=True)
class Vocabulary:
    """Word ids: 0 pads, 1 stands for any word not in the list, then the words in the order given."""

    words: tuple[str, ...]
    index: Mapping[str, int] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "index", {word: i + 2 for i, word in enumerate(self.words)})

    @property
    def size(self) -> int:
        return len(self.words) + 2

    def encode(self, text: str, length: int) -> np.ndarray:
        ids = [self.index.get(word, UNKNOWN) for word in words(text)[:length]]
        out = np.zeros(length, np.int64)
        out[: len(ids)] = ids
        return out

    @classmethod
    def build(cls, texts: Iterable[str], lexicon: Iterable[str] = ()) -> "Vocabulary":
        """Every word of `texts` (most frequent first, ties alphabetical) and then the rest of `lexicon`, sorted."""
        counts = Counter(word for text in texts for word in words(text))
        seen = sorted(counts, key=lambda word: (-counts[word], word))
        return cls((*seen, *sorted(set(lexicon) - set(counts))))

    def to_json(self) -> dict[str, Any]:
        return {"pad": PAD, "unknown": UNKNOWN, "words": list(self.words)}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> "Vocabulary":
        return cls(tuple(data["words"]))


def observer_lexicon(catalogue: Catalogue) -> set[str]:
    """Every word a feedback line can hold, read off the Observer's own output on synthetic states.

    One state per receptacle and door, holding and not, with every category in view at every count from
    one to eleven, and every failure of every skill: the feedback vocabulary follows the Observer's
    wording wherever it changes.
    """
    observer = Observer(catalogue)
    names = tuple(catalogue.receptacles)
    containers = frozenset(name for name, r in catalogue.receptacles.items() if r.opens)
    objects = {f"{category}_{i}": category for j, category in enumerate(catalogue.categories) for i in range(j % 11 + 1)}
    symbols = SceneSymbols(object_category=objects, containers=containers, receptacles=names)
    layout = {name: (names[i - 1] if i else None, names[(i + 1) % len(names)] if i % 2 else None) for i, name in enumerate(names)}
    lines: list[str] = []
    for here in (START, *names):
        for door in ("opened", "closed"):
            for holding in (False, True):
                facts: set[Any] = {("robot_at", here)}
                facts |= {(door, name) for name in containers}
                placed = dict(objects)
                if holding:
                    held = next(iter(placed))
                    del placed[held]
                    facts.add(("holding", held))
                else:
                    facts.add(HAND_EMPTY)
                surface = here if here != START else names[0]
                facts |= {("inside" if surface in containers else "on_top", obj, surface) for obj in placed}
                state = SkillState(frozenset(facts), symbols)
                lines.append(observer.describe(state, layout))
                lines.extend(observer.failure(action, failure, state) for action in build_actions(catalogue)
                             if action.kind is not SkillKind.STOP for failure in Failure)
    lines.extend(observer.one.values())  # "an apple": every category seen alone, whichever one the hand holds above
    return {word for line in lines for word in words(line)}


class ObservationEncoder:
    """Encodes one episode's observations as fixed-shape arrays and keeps the agent's memory of it.

    Call `reset()` at the start of an episode, `encode(observation)` for each observation and
    `record(action)` after each skill. `instruction_tokens` turns the instruction into ids (default: the
    vocabulary); feedback always uses the vocabulary.
    """

    def __init__(self, catalogue: Catalogue, vocabulary: Vocabulary, instruction_tokens: Tokenizer | None = None,
                 instruction_length: int = INSTRUCTION_LENGTH, feedback_length: int = FEEDBACK_LENGTH) -> None:
        self.observer = Observer(catalogue)
        self.vocabulary = vocabulary
        self.instruction_tokens: Tokenizer = instruction_tokens or vocabulary
        self.instruction_length, self.feedback_length = instruction_length, feedback_length
        self.actions = build_actions(catalogue)
        base = self.observer.space()
        places = len(self.observer.receptacle_index)
        self.space = spaces.Dict({
            "instruction": spaces.Box(0, self.instruction_tokens.size - 1, (instruction_length,), np.int64),
            "feedback": spaces.Box(0, vocabulary.size - 1, (feedback_length,), np.int64),
            **{key: value for key, value in base.items() if key not in ("instruction", "feedback")},
            "visited": spaces.MultiBinary(places),
            "last_action": spaces.Discrete(len(self.actions) + 1),
        })
        index = self.observer.receptacle_index
        slots = self.observer.door_slot
        self._pick = np.array([[a.index, self.observer.category_index[a.argument]] for a in self.actions if a.kind is SkillKind.PICK])
        self._place = np.array([[a.index, index[a.argument], slots.get(a.argument, -1)] for a in self.actions if a.kind is SkillKind.PLACE])
        self._doors = {kind: np.array([[a.index, index[a.argument], slots.get(a.argument, -1)] for a in self.actions if a.kind is kind])
                       for kind in (SkillKind.OPEN, SkillKind.CLOSE)}
        self._slot_at = np.full(places, -1)
        for name, slot in slots.items():
            self._slot_at[index[name]] = slot
        self._text_cache: dict[str, np.ndarray] = {}
        self.reset()

    def reset(self) -> None:
        self.visited = np.zeros(len(self.observer.receptacle_index), np.int8)
        self.last_action = len(self.actions)  # none yet

    def record(self, action: int) -> None:
        self.last_action = int(action)

    def _text(self, tokenizer: Tokenizer, text: str, length: int) -> np.ndarray:
        key = f"{id(tokenizer)}\0{text}"
        ids = self._text_cache.get(key)
        if ids is None:
            if len(self._text_cache) > 4096:
                self._text_cache.clear()
            ids = self._text_cache[key] = tokenizer.encode(text, length)
        return ids.copy()

    def encode(self, observation: Mapping[str, Any]) -> dict[str, Any]:
        """The arrays for one observation; marks its location visited (the start pose is not a receptacle)."""
        return {
            "instruction": self._text(self.instruction_tokens, observation["instruction"], self.instruction_length),
            "feedback": self._text(self.vocabulary, observation["feedback"], self.feedback_length),
            **self.view(observation),
        }

    def view(self, observation: Mapping[str, Any]) -> dict[str, Any]:
        """Everything but the two texts: the symbolic view and the agent's memory (marks the location visited)."""
        location = int(observation["location"])
        if location:
            self.visited[location] = 1
        return {
            "location": location,
            "holding": int(observation["holding"]),
            "visible": np.asarray(observation["visible"], np.uint8).copy(),
            "opened": np.asarray(observation["opened"], np.int64).copy(),
            "left": int(observation["left"]),
            "right": int(observation["right"]),
            "visited": self.visited.copy(),
            "last_action": self.last_action,
        }

    def action_mask(self, observation: Mapping[str, Any]) -> np.ndarray:
        """False for the skills the observation proves invalid (see the module docstring), True otherwise."""
        mask = np.ones(len(self.actions), bool)
        location, holding = int(observation["location"]), int(observation["holding"])
        visible, doors = np.asarray(observation["visible"]), np.asarray(observation["opened"])
        slot = self._slot_at[location]
        door = int(doors[slot]) if slot >= 0 else None
        mask[self._pick[:, 0]] = (holding == 0) & (visible[self._pick[:, 1]] > 0)
        mask[self._place[:, 0]] = (holding != 0) & (self._place[:, 1] == location) & ((self._place[:, 2] < 0) | (door == int(Door.OPEN)))
        for kind, rows in self._doors.items():
            wanted = int(Door.CLOSED) if kind is SkillKind.OPEN else int(Door.OPEN)
            mask[rows[:, 0]] = (rows[:, 1] == location) & (rows[:, 2] >= 0) & (door == wanted)
        return mask


class TokenObservation(gym.Wrapper[dict[str, Any], np.int64, dict[str, Any], np.int64], gym.utils.RecordConstructorArgs):
    """The environment with fixed-shape array observations and `action_masks()` (see the module docstring).

    `vocabulary` defaults to the words of the wrapped env's instructions plus every feedback word; build
    one with `Vocabulary.build` for a large dataset, whose instructions would all be parsed otherwise.
    """

    def __init__(self, env: gym.Env[Any, Any], vocabulary: Vocabulary | None = None, instruction_tokens: Tokenizer | None = None,
                 instruction_length: int = INSTRUCTION_LENGTH, feedback_length: int = FEEDBACK_LENGTH) -> None:
        gym.utils.RecordConstructorArgs.__init__(self, vocabulary=vocabulary, instruction_tokens=instruction_tokens,
                                                 instruction_length=instruction_length, feedback_length=feedback_length)
        super().__init__(env)
        base = env.unwrapped
        catalogue = getattr(base, "catalogue", None) or load_catalogue()
        if vocabulary is None:
            episodes = getattr(base, "episodes", None)
            if episodes is None:
                raise LangbenchError("TokenObservation needs a vocabulary for an env without episodes")
            vocabulary = Vocabulary.build((episode.instruction for episode in episodes), observer_lexicon(catalogue))
        self.encoder = ObservationEncoder(catalogue, vocabulary, instruction_tokens, instruction_length, feedback_length)
        self.observation_space = self.encoder.space
        self._raw: Mapping[str, Any] | None = None

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[dict[str, Any], dict[str, Any]]:
        observation, info = self.env.reset(seed=seed, options=options)
        self.encoder.reset()
        self._raw = observation
        return self.encoder.encode(observation), info

    def step(self, action: np.int64 | int) -> tuple[dict[str, Any], SupportsFloat, bool, bool, dict[str, Any]]:
        observation, reward, terminated, truncated, info = self.env.step(action)
        self.encoder.record(int(action))
        self._raw = observation
        return self.encoder.encode(observation), reward, terminated, truncated, info

    def action_masks(self) -> np.ndarray:
        """The skills not proven invalid by the current observation (sb3-contrib's MaskablePPO reads this)."""
        if self._raw is None:
            raise LangbenchError("call reset() before action_masks()")
        return self.encoder.action_mask(self._raw)
