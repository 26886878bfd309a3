"""Why an episode failed, read off the goal tree and the domain, never off the feedback text.

The skills an agent ran are replayed through the domain's reference `apply_skill` from the episode's
start state, so every intermediate state is known; the grounded goal says which facts matter. The
goal's parts are its top-level conjuncts (per branch, for a conditional's `or` of two `and`s); the
active branch is the one whose door condition held at the start. A failed episode gets the first
label that applies, in this order:

gave_up (the server, not the agent), format_error (no readable skill, or the last reply had none),
invalid_skill (the harder variant ended on it), wrong_branch (a part of the other branch that was
false became true), disturbed (a part that held at some point is false at the end), wrong_receptacle
(a goal object put where the active branch does not allow it), wrong_object (an object the goal does
not name was moved), partial (k of n object parts hold at the end, 0 < k), invalid_skill (at least
half the skills were invalid), never_found_target (never stood where a goal object could be seen),
budget (the 32 skills ran out), stopped_early (STOP, or the end of a model's plan, with the goal false).
Each comes with one English sentence with the names filled in.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass

from langbench.domain import HAND_EMPTY, SceneSymbols, accessible_objects, apply_skill, fact_text, robot_location
from langbench.domain.disturbance import RESTING, disturbed_objects
from langbench.domain.skills import STOP
from langbench.env.dataset import CompiledEpisode
from langbench.episodes.symbolic import episode_goal
from langbench.runs.trajectory import EndReason, FailureLabel, GoalFact, StepRecord
from langbench.logic import And, Atom, Expr, Fact, Not, Or
from langbench.logic.evaluate import holds
from langbench.logic.expr import atoms

PRECONDITIONS = {  # env.state.Failure values in words
    "not_in_scene": "not in this house", "at_start": "the robot is at its start pose", "hand_full": "hand full",
    "not_here": "no such object here", "closed": "container closed", "hand_empty": "hand empty",
    "not_there": "the robot is not there", "does_not_open": "not a container", "already_open": "already open",
    "already_closed": "already closed",
}


@dataclass(frozen=True)
class Diagnosis:
    """The goal's ground facts at the start and end, and, for a failure, its label with an explanation."""

    goal_facts: list[GoalFact]
    label: FailureLabel | None
    explanation: str | None


def replay(initial: frozenset[Fact], symbols: SceneSymbols, skills: Sequence[str]) -> list[frozenset[Fact]]:
    """The state before the first skill and after each one (an invalid skill or STOP changes nothing)."""
    states = [initial]
    for skill in skills:
        after = apply_skill(states[-1], skill, symbols) if skill != STOP else None
        states.append(after if after is not None else states[-1])
    return states


def _literals(expr: Expr, positive: bool = True) -> list[tuple[Atom, bool]]:
    """Every atom of a ground expression with its polarity (False under an odd number of nots)."""
    if isinstance(expr, Atom):
        return [(expr, positive)]
    if isinstance(expr, Not):
        return _literals(expr.child, not positive)
    if isinstance(expr, (And, Or)):
        return [literal for child in expr.children for literal in _literals(child, positive)]
    raise TypeError(f"a ground goal has no {type(expr).__name__}")


def _parts(expr: Expr) -> tuple[Expr, ...]:
    return expr.children if isinstance(expr, And) else (expr,)


def _words(name: str) -> str:
    return name.replace("_", " ")


def describe(fact: Fact) -> str:
    """A fact in words: 'apple_1 on the sofa', 'the fridge open', 'holding bowl_2'."""
    name, *args = fact
    if name in RESTING:
        return f"{args[0]} {'on' if name == 'on_top' else 'in'} the {_words(args[1])}"
    if name in ("opened", "closed"):
        return f"the {_words(args[0])} {'open' if name == 'opened' else 'closed'}"
    if name == "holding":
        return f"holding {args[0]}"
    if name == "robot_at":
        return f"the robot at the {_words(args[0])}"
    return "the hand empty" if fact == HAND_EMPTY else fact_text(fact)


def _part_text(part: Expr) -> str:
    """A goal part in words, quoted: at most three of its facts, joined as the part joins them."""
    literals = _literals(part)
    texts = [("not " if not positive else "") + describe((atom.predicate, *atom.args)) for atom, positive in literals[:3]]
    return "\u2018" + (" or " if isinstance(part, Or) else " and ").join(texts) + (" ..." if len(literals) > 3 else "") + "\u2019"


def _branches(written: tuple[Expr, ...], ground: tuple[Expr, ...]) -> list[tuple[Expr, ...]]:
    """The goal's parts per branch: a conditional (an `or` among the written top-level parts) has one per
    alternative, its conjuncts with the other top-level parts; any other goal has one (grounding keeps the
    top level's shape, so the written and ground parts match by position)."""
    choice = next((i for i, part in enumerate(written) if isinstance(part, Or)), None)
    if choice is None:
        return [ground]
    rest = ground[:choice] + ground[choice + 1:]
    alternatives = ground[choice].children  # type: ignore[union-attr]
    return [(*_parts(alternative), *rest) for alternative in alternatives]


class _Episode:
    """The replayed states of one episode against its grounded goal."""

    def __init__(self, compiled: CompiledEpisode, skills: Sequence[str]) -> None:
        self.objects = set(compiled.symbols.object_category)
        self.goal = compiled.goal
        self.named = compiled.named  # every entity any branch of the goal names
        self.states = replay(compiled.initial, compiled.symbols, skills)
        self.skills = skills
        self.symbols = compiled.symbols
        self.branches = _branches(_parts(episode_goal(compiled.episode)), _parts(self.goal))
        self.active = max(range(len(self.branches)), key=lambda b: all(holds(p, self.start) for p in self.branches[b] if not self.mentions_object(p)))

    @property
    def start(self) -> frozenset[Fact]:
        return self.states[0]

    @property
    def end(self) -> frozenset[Fact]:
        return self.states[-1]

    def mentions_object(self, part: Expr) -> bool:
        return any(arg in self.objects for atom in atoms(part) for arg in atom.args)

    def object_parts(self, branch: int) -> list[Expr]:
        return [part for part in self.branches[branch] if self.mentions_object(part)]

    def allowed(self, obj: str) -> tuple[set[str], set[str]]:
        """Where the active branch wants `obj` (on or in), and where it must not be."""
        wanted, banned = set(), set()
        for part in self.branches[self.active]:
            for atom, positive in _literals(part):
                if atom.predicate in RESTING and atom.args[0] == obj:
                    (wanted if positive else banned).add(atom.args[1])
        return wanted, banned

    def step_text(self, index: int) -> str:
        return f"step {index + 1} ({self.skills[index]})"


def _first(diagnosis: _Episode, steps: Sequence[StepRecord], end: EndReason, format_errors: int, replies: int,
           last_reply_unread: bool, gave_up: str | None) -> tuple[FailureLabel, str]:
    """The label of a failed episode and its sentence (the module docstring gives the order)."""
    d = diagnosis
    invalid = [(i, s) for i, s in enumerate(steps) if not s.valid]
    if end is EndReason.GAVE_UP:
        return FailureLabel.GAVE_UP, f"The model server failed and the episode was abandoned: {gave_up}."
    if format_errors and (not steps or last_reply_unread):
        return FailureLabel.FORMAT_ERROR, (f"{format_errors} of {replies} replies held no skill the parser could read"
                                           f"{', the last one included' if last_reply_unread else ''}.")
    if holds(d.goal, d.end):  # the harder variant: the goal held, but no STOP said so
        if end is EndReason.BUDGET:
            return FailureLabel.BUDGET, f"The goal held, but all {len(steps)} skills ran out without the STOP the harder variant needs."
        return FailureLabel.STOPPED_EARLY, "The goal held, but the model's plan ended without the STOP the harder variant needs."
    if end is EndReason.INVALID and invalid:
        i, step = invalid[-1]
        return FailureLabel.INVALID_SKILL, f"{d.step_text(i)} was invalid ({_precondition(step)}), which ends a harder episode."
    for branch in range(len(d.branches)):
        if branch == d.active:
            continue
        done = [p for p in d.object_parts(branch) if not holds(p, d.start) and holds(p, d.end)]
        if done:
            condition = " and ".join(dict.fromkeys(_part_text(p) for p in d.branches[d.active] if not d.mentions_object(p)))
            return FailureLabel.WRONG_BRANCH, f"With {condition} at the start, the agent did the other branch: {_part_text(done[0])}."
    for part in d.branches[d.active]:
        if part == Atom("hand_empty", ()) or holds(part, d.end):
            continue
        held = next((i for i, state in enumerate(d.states[:-1]) if holds(part, state)), None)
        if held is not None:
            when = "at the start" if held == 0 else f"after {d.step_text(held - 1)}"
            return FailureLabel.DISTURBED, f"The goal part {_part_text(part)} held {when} but not at the end."
    for i, skill in enumerate(d.skills):
        before, after = d.states[i], d.states[i + 1]
        if not skill.startswith("place(") or before == after:
            continue
        obj = next(fact[1] for fact in before if fact[0] == "holding")
        receptacle = robot_location(after)
        wanted, banned = d.allowed(obj)
        if obj in d.named and (wanted or banned) and (receptacle in banned or (wanted and receptacle not in wanted)):
            asked = f"it asks for the {' or the '.join(map(_words, sorted(wanted)))}" if wanted else f"it must leave the {_words(receptacle)}"
            return FailureLabel.WRONG_RECEPTACLE, f"{d.step_text(i)} put {obj} on the {_words(receptacle)}, where the goal does not allow it ({asked})."
    for i in range(len(d.skills)):
        stray = disturbed_objects(d.states[i], d.states[i + 1], d.named)  # the harder variant's rule, step by step
        if stray:
            return FailureLabel.WRONG_OBJECT, f"{d.step_text(i)} moved {stray[0]}, which the goal does not name."
    parts = d.object_parts(d.active)
    held_parts = [p for p in parts if holds(p, d.end)]
    if len(parts) > 1 and 0 < len(held_parts) < len(parts):
        missing = next(p for p in parts if not holds(p, d.end))
        return FailureLabel.PARTIAL, f"{len(held_parts)} of {len(parts)} goal parts held at the end; missing: {_part_text(missing)}."
    if invalid and 2 * len(invalid) >= len(steps):
        common, count = Counter(_precondition(s) for _, s in invalid).most_common(1)[0]
        return FailureLabel.INVALID_SKILL, f"{len(invalid)} of {len(steps)} skills were invalid, most often {common} ({count} times)."
    targets = sorted({arg for p in parts for atom in atoms(p) for arg in atom.args if arg in d.objects})
    if targets and not any(set(targets) & set(accessible_objects(s, robot_location(s), d.symbols)) for s in d.states):
        where = ", ".join(describe(f) for f in sorted(d.start) if f[0] in RESTING and f[1] in targets[:3])
        return FailureLabel.NEVER_FOUND_TARGET, f"The agent never stood where a goal object could be seen ({where} at the start)."
    false = next((p for p in d.branches[d.active] if not holds(p, d.end)), d.goal)
    if end is EndReason.BUDGET:
        return FailureLabel.BUDGET, f"All {len(steps)} skills ran out with {_part_text(false)} still false."
    how = "The agent said STOP" if end is EndReason.STOP else "The model's plan ran out"
    return FailureLabel.STOPPED_EARLY, f"{how} after {len(steps)} skills with {_part_text(false)} still false."


def _precondition(step: StepRecord) -> str:
    kind = step.skill.partition("(")[0]
    return f"{kind}: {PRECONDITIONS.get(step.failure or '', step.failure or 'invalid')}"


def diagnose(
    compiled: CompiledEpisode, end_facts: frozenset[Fact], steps: Sequence[StepRecord], end: EndReason, success: bool,
    format_errors: int = 0, replies: int = 0, last_reply_unread: bool = False, gave_up: str | None = None,
) -> Diagnosis:
    """The goal facts at the start and the end (`end_facts`) of a played episode and, if it failed, why."""
    facts = sorted({(atom.predicate, *atom.args) for atom in atoms(compiled.goal)})
    goal_facts = [GoalFact(fact=fact_text(f), start=f in compiled.initial, end=f in end_facts) for f in facts]
    if success:
        return Diagnosis(goal_facts, None, None)
    label, explanation = _first(_Episode(compiled, [step.skill for step in steps]), steps, end, format_errors, replies,
                                last_reply_unread, gave_up)
    return Diagnosis(goal_facts, label, explanation)
