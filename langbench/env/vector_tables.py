"""The batched env's integer tables: each episode compiled once, and every sentence of a feedback line as token rows.

A step of the batched env (env/vector_kernel.py) reads only these arrays. Per catalogue: the
actions as (kind, argument), and a `PhraseBank` holding the token ids of every sentence the
Observer can write (where the robot is, what stands beside it, a door, "two apples", what it
holds, every failure of every action at every place), each made by the Observer's own methods and
the vocabulary, so the batch says exactly what the single env says. Per episode (`EpisodeTables`,
filled as episodes are first drawn): its objects (category, start, named by the goal) in id
order, its receptacles and doors, its neighbours, its instruction's tokens, and its grounded goal
and subgoals as programs over atoms the state arrays answer. Compiling checks that the start
facts are exactly what the arrays say they are, so a state the arrays cannot hold is refused.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from langbench.domain import HAND_EMPTY, START, Failure, robot_location
from langbench.env.actions import Action, SkillKind
from langbench.env.dataset import CompiledEpisode
from langbench.env.observe import Observer
from langbench.env.wrappers import PAD, Tokenizer, Vocabulary, words
from langbench.errors import LangbenchError
from langbench.logic import And, Atom, Expr, Fact, Not, Or

KINDS = (SkillKind.NAV, SkillKind.PICK, SkillKind.PLACE, SkillKind.OPEN, SkillKind.CLOSE, SkillKind.STOP)
FAILURES = tuple(Failure)
MAX_COUNT = 64  # objects of one category a feedback line can count ("sixty-four" is never needed; the bank says "64")

# Goal programs: an atom pushes its truth, NOT pops one, AND/OR pop `a` values (postfix).
FALSE, ROBOT_AT, HAND_FREE, HOLDING, RESTS, OPENED, CLOSED, NOT, AND, OR = range(10)


class PhraseBank:
    """Token rows of sentences, deduplicated: phrase i is bank[start[i]:start[i] + length[i]]."""

    def __init__(self, vocabulary: Vocabulary) -> None:
        self.vocabulary = vocabulary
        self._ids: dict[str, int] = {}
        self._rows: list[np.ndarray] = []

    def add(self, text: str) -> int:
        found = self._ids.get(text)
        if found is None:
            found = self._ids[text] = len(self._rows)
            self._rows.append(self.vocabulary.encode(text, len(words(text))))
        return found

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        lengths = np.array([len(row) for row in self._rows], np.int64)
        starts = np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(np.int64)
        bank = np.concatenate(self._rows).astype(np.int64)
        assert not (bank == PAD).any(), "a feedback phrase holds PAD: the step's clearing of the last line stops at the first PAD"
        return bank, starts, lengths


class CatalogueTables:
    """The actions and the feedback sentences of one catalogue and vocabulary, as arrays (see the module docstring)."""

    def __init__(self, observer: Observer, actions: Sequence[Action], vocabulary: Vocabulary) -> None:
        index = observer.receptacle_index
        places = self.places = tuple(sorted(index, key=index.__getitem__))  # location index -> name (0 is the start)
        self.location_of = index
        self.category_of = observer.category_index
        self.categories = tuple(sorted(observer.category_index, key=observer.category_index.__getitem__))
        self.action_kind = np.array([KINDS.index(a.kind) for a in actions], np.int64)
        self.action_argument = np.array([observer.category_index[a.argument] if a.kind is SkillKind.PICK
                                         else index.get(a.argument, 0) for a in actions], np.int64)
        self.pick_row = self._rows_by(actions, SkillKind.PICK, len(observer.category_index))  # category -> its pick's action (-1)
        self.place_row = self._rows_by(actions, SkillKind.PLACE, len(places))  # location -> its place's action (-1)
        self.open_row = self._rows_by(actions, SkillKind.OPEN, len(places))
        self.close_row = self._rows_by(actions, SkillKind.CLOSE, len(places))
        self.masked_rows = np.array([a.index for a in actions if a.kind in (SkillKind.PICK, SkillKind.PLACE, SkillKind.OPEN, SkillKind.CLOSE)],
                                    np.int64)  # the rows a mask can rule out
        self.door_slot = np.full(len(places), -1, np.int64)
        for name, slot in observer.door_slot.items():
            self.door_slot[index[name]] = slot
        self.doors = len(observer.door_slot)
        self.by_name = np.array(sorted(range(len(self.categories)), key=lambda c: self.categories[c]), np.int64)
        bank = PhraseBank(vocabulary)
        count = len(places)
        self.at = np.array([bank.add(observer.at(name)) for name in places], np.int64)
        named = (None, *places[1:])  # 0 in a neighbour table means nothing stands there
        self.beside = np.array([[bank.add(observer.beside(left, right)) for right in named] for left in named], np.int64)
        self.door = np.array([[bank.add(observer.door(name, opened)) if name in observer.door_slot else 0 for opened in (False, True)]
                              for name in places], np.int64)
        self.nothing = bank.add(observer.NOTHING_SEEN)
        self.see = bank.add("You see")
        self.and_ = bank.add("and")
        self.thing = np.array([[bank.add(observer.thing(c, n)) if n else 0 for n in range(MAX_COUNT + 1)] for c in self.categories], np.int64)
        self.holding = np.array([bank.add(observer.holding_line(c)) for c in self.categories], np.int64)
        self.failure = np.array([[[bank.add(observer.failure_at(action, failure, here)) for here in places] for failure in FAILURES]
                                 if action.kind is not SkillKind.STOP else [[0] * count] * len(FAILURES) for action in actions],
                                np.int64)
        self.bank, self.phrase_start, self.phrase_length = bank.arrays()

    def _rows_by(self, actions: Sequence[Action], kind: SkillKind, size: int) -> np.ndarray:
        rows = np.full(size, -1, np.int64)
        for action in actions:
            if action.kind is kind:
                rows[self.action_argument[action.index]] = action.index
        return rows


class EpisodeTables:
    """Every compiled episode's arrays, one row per episode index; rows are filled the first time an episode is drawn."""

    def __init__(self, episodes: int, catalogue: CatalogueTables, instruction_tokens: Tokenizer, instruction_length: int) -> None:
        self.catalogue, self.tokens, self.instruction_length = catalogue, instruction_tokens, instruction_length
        places = len(catalogue.places)
        self.ready = np.zeros(episodes, bool)
        self.objects = np.zeros(episodes, np.int64)
        self.width = 8  # objects per episode the object tables hold; doubled when an episode has more
        self.category = np.zeros((episodes, self.width), np.int64)
        self.start = np.zeros((episodes, self.width), np.int64)
        self.named = np.zeros((episodes, self.width), bool)
        self.in_scene = np.zeros((episodes, places), bool)
        self.container = np.zeros((episodes, places), bool)
        self.opened = np.zeros((episodes, places), bool)
        self.left = np.zeros((episodes, places), np.int64)
        self.right = np.zeros((episodes, places), np.int64)
        self.instruction = np.zeros((episodes, instruction_length), np.int64)
        self.goal = np.zeros(episodes, np.int64)  # the goal's program: its index in `programs`
        self.subgoals = np.zeros(episodes, np.int64)  # the first subgoal's program
        self.subgoal_count = np.zeros(episodes, np.int64)
        self.origin = np.zeros(episodes, np.int64)  # where the robot starts
        self.object_ids: dict[int, tuple[str, ...]] = {}
        self.program_ops = np.zeros((1024, 3), np.int64)  # programs' ops end to end; grown by doubling
        self.program_start = np.zeros(256, np.int64)
        self.program_length = np.zeros(256, np.int64)
        self.programs = self.used = 0
        self.longest = 1  # the deepest stack a program needs

    def fill(self, index: int, compiled: CompiledEpisode) -> None:
        """Compile one episode into row `index` (see the module docstring); refuses a start state the arrays cannot hold."""
        tables, symbols = self.catalogue, compiled.symbols
        ids = tuple(sorted(symbols.object_category))
        slot = {obj: i for i, obj in enumerate(ids)}
        if len(ids) > MAX_COUNT:
            raise LangbenchError(f"{len(ids)} objects: the batched env holds at most {MAX_COUNT} per episode", compiled.episode.episode_id)
        while len(ids) > self.width:
            self.widen()
        location = {name: tables.location_of[name] for name in (START, *symbols.receptacles)}
        where = {fact[1]: location[fact[2]] for fact in compiled.initial if fact[0] in ("on_top", "inside")}
        self.objects[index] = len(ids)
        self.category[index] = 0
        self.category[index, : len(ids)] = [tables.category_of[symbols.object_category[obj]] for obj in ids]
        self.start[index] = 0
        self.start[index, : len(ids)] = [where.get(obj, -1) for obj in ids]
        self.named[index] = False
        self.named[index, : len(ids)] = [obj in compiled.named for obj in ids]
        self.in_scene[index] = self.container[index] = self.opened[index] = False
        self.in_scene[index, [location[r] for r in symbols.receptacles]] = True
        self.container[index, [location[c] for c in symbols.containers]] = True
        self.opened[index, [location[f[1]] for f in compiled.initial if f[0] == "opened"]] = True
        self.left[index] = self.right[index] = 0
        for name, (left, right) in compiled.layout.items():
            self.left[index, location[name]] = 0 if left is None else location[left]
            self.right[index, location[name]] = 0 if right is None else location[right]
        self.instruction[index] = self.tokens.encode(compiled.episode.instruction, self.instruction_length)
        compile_atom = _AtomCompiler(location, slot, symbols.containers)
        self.goal[index] = self._add(compile_atom.program(compiled.goal))
        self.subgoals[index] = self.programs
        for subgoal in compiled.subgoals:
            self._add(compile_atom.program(And(tuple(Atom(fact[0], tuple(fact[1:])) for fact in sorted(subgoal)))))
        self.subgoal_count[index] = len(compiled.subgoals)
        self.object_ids[index] = ids
        self.origin[index] = location[robot_location(compiled.initial)]
        start_facts = self.facts(index, location=int(self.origin[index]), held=-1, at=self.start[index, : len(ids)], opened=self.opened[index])
        if start_facts != compiled.initial:
            extra = sorted(compiled.initial ^ start_facts)[0]
            raise LangbenchError(f"the batched env cannot hold this start state (fact {extra} differs); use LanguageRearrangementEnv",
                                 compiled.episode.episode_id)
        self.ready[index] = True

    def facts(self, index: int, location: int, held: int, at: np.ndarray, opened: np.ndarray) -> frozenset[Fact]:
        """The fact set the arrays of one copy stand for (the single env's `facts()`)."""
        tables, ids = self.catalogue, self.object_ids.get(index, ())
        places = tables.places
        facts: set[Fact] = set()
        facts.add(("robot_at", places[location]))
        facts.add(HAND_EMPTY if held < 0 else ("holding", ids[held]))
        for obj, place in zip(ids, at):
            if place >= 0:
                facts.add(("inside" if self.container[index, place] else "on_top", obj, places[place]))
        for place in np.flatnonzero(self.container[index]):
            facts.add(("opened" if opened[place] else "closed", places[place]))
        return frozenset(facts)

    def _add(self, program: list[tuple[int, int, int]]) -> int:
        ops = np.array(program, np.int64).reshape(-1, 3)
        while self.used + len(ops) > len(self.program_ops):
            self.program_ops = np.concatenate([self.program_ops, np.zeros_like(self.program_ops)])
        if self.programs == len(self.program_start):
            self.program_start = np.concatenate([self.program_start, np.zeros_like(self.program_start)])
            self.program_length = np.concatenate([self.program_length, np.zeros_like(self.program_length)])
        self.program_ops[self.used: self.used + len(ops)] = ops
        self.program_start[self.programs], self.program_length[self.programs] = self.used, len(ops)
        self.used += len(ops)
        self.programs += 1
        self.longest = max(self.longest, len(ops))
        return self.programs - 1

    def widen(self) -> None:
        """Twice as many object slots per episode."""
        self.width *= 2
        for name in ("category", "start", "named"):
            old = getattr(self, name)
            wider = np.zeros((old.shape[0], self.width), old.dtype)
            wider[:, : old.shape[1]] = old
            setattr(self, name, wider)

    def arrays(self) -> dict[str, Any]:
        return {name: getattr(self, name) for name in ("objects", "category", "start", "named", "in_scene", "container", "opened", "left",
                                                        "right", "instruction", "goal", "subgoals", "subgoal_count", "origin",
                                                        "program_ops", "program_start", "program_length")}


class _AtomCompiler:
    """A grounded goal as a postfix program over the state arrays' atoms; an atom no state can make true is FALSE."""

    def __init__(self, location: dict[str, int], slot: dict[str, int], containers: frozenset[str]) -> None:
        self.location, self.slot, self.containers = location, slot, containers

    def program(self, expr: Expr) -> list[tuple[int, int, int]]:
        if isinstance(expr, Atom):
            return [self._atom(expr.predicate, expr.args)]
        if isinstance(expr, Not):
            return [*self.program(expr.child), (NOT, 0, 0)]
        if isinstance(expr, (And, Or)):
            ops = [op for child in expr.children for op in self.program(child)]
            return [*ops, (AND if isinstance(expr, And) else OR, len(expr.children), 0)]
        raise LangbenchError(f"the batched env needs a grounded goal, not {type(expr).__name__}")

    def _atom(self, predicate: str, args: tuple[str, ...]) -> tuple[int, int, int]:
        place, slot, containers = self.location, self.slot, self.containers
        if predicate == "robot_at" and len(args) == 1 and args[0] in place:
            return ROBOT_AT, place[args[0]], 0
        if predicate == "hand_empty" and not args:
            return HAND_FREE, 0, 0
        if predicate == "holding" and len(args) == 1 and args[0] in slot:
            return HOLDING, slot[args[0]], 0
        if predicate in ("on_top", "inside") and len(args) == 2 and args[0] in slot and args[1] in place and args[1] != START \
                and (predicate == "inside") == (args[1] in containers):
            return RESTS, slot[args[0]], place[args[1]]
        if predicate in ("opened", "closed") and len(args) == 1 and args[0] in containers:
            return (OPENED if predicate == "opened" else CLOSED), place[args[0]], 0
        return FALSE, 0, 0
