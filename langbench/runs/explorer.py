"""The non-privileged explorer baseline: keyword matching on the instruction, then a sweep of the house.

What it reads off the instruction (lower-cased, whole words): the categories and receptacles it
names, in reading order. A receptacle after "from"/"off", or right after an object ("the apple on
the sofa"), is a source; one named relative to another ("left of the sofa") is ignored. Each object
goes to the first non-source receptacle named after its last mention (else the last one named);
two objects with sources and no target swap places. A conditional
("if the fridge is open ... otherwise ...") keeps the first object when the container is in the
state named first, else the second. With no object named it opens, closes or walks to what is named.
What it does: visit sources first, then every other receptacle in turn, opening closed containers to
look inside (never the one a condition is about), carry each target it sees to its destination, close
what it was told to close, then STOP. It reads only observations, never the reset info.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import Any

import numpy as np

from langbench.domain import parse_skill
from langbench.env.actions import STOP
from langbench.env.observe import Door
from langbench.world import Catalogue, load_catalogue

Observation = dict[str, Any]
_CONDITIONAL = re.compile(r"\b(if|in case|provided|should|whether|otherwise)\b")
_OPEN = re.compile(r"\bopen(ed)?\b")
_CLOSED = re.compile(r"\b(close|closed|shut)\b")
_SOURCE = re.compile(r"\b(from|off)( of)?( the| a| an)? *$")
_RESTING = re.compile(r"^ +(lying |sitting |that is |which is )?(on|in|inside|at)( top of)? the *$")
_SWAP = re.compile(r"\b(swap|switch|trade|transpose|exchange|change places|reverse the spots)\b")
_RELATIVE = re.compile(r"\b(left|right|next to|beside)( of)?( the)? *$")
_SIDE = re.compile(r"\bto the (left|right) of the *$")
_SUBJECT = re.compile(r"\b(i|you|we|they|it) +$")
_VERB = re.compile(r" +(be|stay|remain|see|find|go|sit|rest|wait|keep|leave)\b")


def mentions(text: str, phrases: dict[str, tuple[str, ...]]) -> list[tuple[int, int, str]]:
    """(start, end, name) of every whole-word mention of each name's phrases, in reading order."""
    found = {
        (m.start(), m.end(), name)
        for name, options in phrases.items() for phrase in options for m in re.finditer(rf"\b{re.escape(phrase)}\b", text)
    }
    return sorted(found)


def is_modal_can(text: str, start: int, end: int) -> bool:
    """Whether the mention text[start:end] is the verb "can" ("every sponge you can find"), not the category."""
    return text[start:end] == "can" and bool(_SUBJECT.search(text[:start]) or _VERB.match(text, end))


def source_mentions(text: str, places: list[tuple[int, str]], objects: list[tuple[int, int, str]]) -> dict[int, str | None]:
    """Per receptacle mention: the category it is the source of ("" if unknown), or None for a target.

    "from/off the R" is a source. "the apple on the R" is where the apple lies only if a plain target
    ("... to the chair") follows or the instruction asks for a swap; else it says where to put it.
    """
    swap = _SWAP.search(text) is not None
    resting, plain = {}, []
    for at, _ in places:
        before = [(start, end, name) for start, end, name in objects if end <= at]
        if _SOURCE.search(text[:at]):
            resting[at] = (before[-1][2] if before else "", True)
        elif before and _RESTING.match(text[before[-1][1]:at]):
            resting[at] = (before[-1][2], False)
        else:
            plain.append(at)
    return {
        at: resting[at][0] if at in resting and (resting[at][1] or swap or any(t > at for t in plain)) else None
        for at, _ in places
    }


class ExplorerAgent:
    """Keyword matching plus systematic exploration; see the module docstring for the rules."""

    def __init__(self, action_names: Sequence[str], rng: np.random.Generator, catalogue: Catalogue | None = None) -> None:
        catalogue = catalogue or load_catalogue()
        self.index = {name: i for i, name in enumerate(action_names)}
        self.receptacles = [parse_skill(n)[1] for n in action_names if n.startswith("nav(")]
        self.categories = [parse_skill(n)[1] for n in action_names if n.startswith("pick(")]
        self.containers = [parse_skill(n)[1] for n in action_names if n.startswith("open(")]
        self.category_phrases = {c: (catalogue.categories[c].noun.lower(), catalogue.categories[c].plural_noun.lower()) for c in self.categories}
        self.receptacle_phrases = {r: (catalogue.receptacles[r].noun.lower(),) for r in self.receptacles}
        self._clear()

    def _clear(self) -> None:
        self.pending: list[str] = []
        self.every = False
        self.destination: dict[str, str] = {}
        self.order: list[str] = []
        self.explored: set[str] = set()
        self.keep_shut: set[str] = set()
        self.chores: list[str] = []
        self.finally_close: list[str] = []
        self.branch: tuple[str, bool, list[str]] | None = None  # (container, first named state is open, objects)
        self.relations: dict[str, tuple[str, str]] = {}  # placeholder destination -> (side, anchor receptacle)
        self.sources: list[str] = []  # receptacles the instruction names as where an object lies
        self.doors: dict[str, bool] = {}  # container -> open, as last seen there
        self.last = ""

    def reset(self, observation: Observation, info: dict[str, Any]) -> None:
        self._clear()
        text = observation["instruction"].lower()
        objects = [m for m in mentions(text, self.category_phrases) if not is_modal_can(text, m[0], m[1])]
        places = []
        for at, _, name in mentions(text, self.receptacle_phrases):
            side = _SIDE.search(text[:at])
            if side is not None:  # a target known only by its neighbour: a placeholder resolved on the way
                relative = f"{side.group(1)} of {name}"
                self.relations[relative] = (side.group(1), name)
                places.append((at, relative))
            elif not _RELATIVE.search(text[:at]):
                places.append((at, name))
        named = list(dict.fromkeys(name for _, name in places if name not in self.relations))
        if not objects:
            self._chores_for(text, named)
            return
        source_of = source_mentions(text, places, objects)
        sources = list(dict.fromkeys(name for at, name in places if source_of[at] is not None))
        self.sources = sources
        self.pending = list(dict.fromkeys(name for _, _, name in objects))
        self.every = bool(re.search(r"\b(all|every)\b", text)) or any(
            re.search(rf"\b{re.escape(self.category_phrases[c][1])}\b", text) for c in self.pending
        )
        targets = [(at, name) for at, name in places if source_of[at] is None]
        condition = next((name for name in named if name in self.containers), None)
        if condition is not None and _CONDITIONAL.search(text) and len(self.pending) >= 2:
            said_open, said_closed = _OPEN.search(text), _CLOSED.search(text)
            first_is_open = said_open is not None and (said_closed is None or said_open.start() < said_closed.start())
            self.branch = (condition, first_is_open, self.pending[:2])
            targets = [(at, name) for at, name in targets if name != condition]
            self.keep_shut.add(condition)
        spare = next((r for r in self.receptacles if r not in named and r not in self.containers), self.receptacles[0])
        fallback = targets[-1][1] if targets else spare
        for category in self.pending:
            last = max(at for at, _, name in objects if name == category)
            self.destination[category] = next((name for at, name in targets if at > last), fallback)
        origin = {source_of[at]: name for at, name in places if source_of[at]}
        if not targets and len(self.pending) == 2 and all(c in origin for c in self.pending):
            first_object, second_object = self.pending  # a swap: each goes where the other lies
            self.destination = {first_object: origin[second_object], second_object: origin[first_object]}
        if _CLOSED.search(text) and not _CONDITIONAL.search(text):
            self.finally_close = [name for name in named if name in self.containers]
        goals = set(self.destination.values())
        middle = [name for name in self.receptacles if name not in sources and name not in goals]
        self.order = sources + middle + [name for name in self.receptacles if name in goals and name not in sources]

    def _chores_for(self, text: str, named: list[str]) -> None:
        """No object named: open or close the containers named, or walk to the last receptacle named."""
        verb = "open" if _OPEN.search(text) else "close" if _CLOSED.search(text) else None
        targets = [name for name in named if name in self.containers] if verb else named[-1:]
        for name in targets:
            self.chores += [f"nav({name})"] + ([f"{verb}({name})"] if verb else [])

    def _look(self, observation: Observation, location: str | None) -> str | None:
        """Walk to what a condition or a relation depends on; decide once there. None when nothing is pending."""
        if self.branch is not None:
            container, first_is_open, (first, second) = self.branch
            if location != container and container not in self.explored:
                return f"nav({container})"
            door = observation["opened"][self.containers.index(container)]
            self.pending = [first if (door == Door.OPEN) == first_is_open else second]
            self.branch = None
        for relative, (side, anchor) in list(self.relations.items()):
            if location != anchor and anchor not in self.explored:
                return f"nav({anchor})"
            found = self._neighbour(observation, side)
            self.destination = {c: found if goal == relative else goal for c, goal in self.destination.items()}
            self.order = [name for name in self.order if name != found] + [found]
            del self.relations[relative]
        return None

    def _neighbour(self, observation: Observation, side: str) -> str:
        """The receptacle standing on `side` ("left" or "right") of where the robot stands (the first one if none)."""
        neighbour = int(observation[side])
        return self.receptacles[neighbour - 1] if neighbour else self.receptacles[0]

    def _choose(self, observation: Observation) -> str:
        location = self.receptacles[observation["location"] - 1] if observation["location"] else None
        for name, door in zip(self.containers, observation["opened"]):
            if door != Door.UNKNOWN:  # seen where it stands: remember it, the view forgets on leaving
                self.doors[name] = door == Door.OPEN
        if self.last.startswith("nav(") and location != parse_skill(self.last)[1]:
            self.explored.add(parse_skill(self.last)[1])  # not in this house
        if self.chores:
            return self.chores.pop(0)
        looking = self._look(observation, location)
        if looking is not None:
            return looking
        held = self.categories[observation["holding"] - 1] if observation["holding"] else None
        opened = self.doors
        if held is not None:
            goal = self.destination.get(held, self.receptacles[0])
            if location != goal:
                return f"nav({goal})"
            if location in opened and not opened[location]:
                return f"open({location})"
            if not self.every and held in self.pending:
                self.pending.remove(held)
            return f"place({location})"
        if location is not None and self.pending:
            if location in opened and not opened[location] and location not in self.keep_shut:
                return f"open({location})"
            for category in self.pending:
                if observation["visible"][self.categories.index(category)] and self.destination[category] != location:
                    return f"pick({category})"
            self.explored.add(location)
        if self.pending:
            for name in self.order:
                if name not in self.explored and name not in self.keep_shut:
                    return f"nav({name})"
        for name in self.finally_close:
            if opened.get(name, True):  # open when last seen, or never seen: go and close it
                return f"nav({name})" if location != name else f"close({name})"
        return STOP

    def act(self, observation: Observation) -> int:
        self.last = self._choose(observation)
        return self.index[self.last]
