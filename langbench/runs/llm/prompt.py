"""The prompt a language-model agent is given: skill rules, the episode's actions and names, two examples.

A prompt template is text with `$receptacles`, `$containers`, `$objects` and `$actions` placeholders
(Python's string.Template), rendered per episode into the system message; the instruction follows
as the first user message. Names are written as the instruction writes them ("black table"), and
every skill taught maps to an action of the environment's action space (tests hold the two to it):
the skill lines are the skill table's (domain/table.py), one per skill the house has entities for,
and the budget is the table's.
"""

from __future__ import annotations

import hashlib
import string
from dataclasses import dataclass
from pathlib import Path

from langbench.domain import DOMAIN, Domain, entities
from langbench.episodes import Episode
from langbench.episodes.symbolic import episode_symbols
from langbench.errors import LangbenchError
from langbench.world import Catalogue

PLACEHOLDERS = ("receptacles", "containers", "objects", "actions")

DEFAULT_TEMPLATE = f"""\
You control a household robot through a handful of high-level skills. Answer every message with a
plan: the skills to run, in order, one per line, and nothing else.

The skills you can use in this house:
$actions

What the skills require:
- The robot holds at most one object. Pick it, then place it before you pick another.
- pick(object) takes an object of that kind from the receptacle the robot stands at; navigate there first.
- place(receptacle) puts the held object on (or into) the receptacle the robot stands at.
- The containers ($containers) must be opened before you pick from them or place into them, and the robot must stand at a container to open or close it.
- You may not know where an object is. Then look for it: navigate to receptacles you have not visited yet, opening the closed containers on the way.
- Leave every container as the instruction asks; close one again only if told to.
- Write STOP when the instruction is done. You have {DOMAIN.budget} skills in all.

Receptacles: $receptacles.
Objects that may be in the house: $objects.

Example 1
Instruction: Move a bowl from the sink to the sofa.
Plan:
navigate(sink)
pick(bowl)
navigate(sofa)
place(sofa)
STOP

Example 2
Instruction: Put an apple in the fridge.
Plan:
navigate(black table)
navigate(brown table)
pick(apple)
navigate(fridge)
open(fridge)
place(fridge)
STOP
"""
INSTRUCTION = "Instruction: {instruction}"
AFTER_FAILURE = "{feedback} Give a new plan from here."
AFTER_PLAN = "{feedback} The plan has ended but the instruction is not done yet. Give a new plan from here."
AFTER_FORMAT_ERROR = "I could not read a skill in your answer. Write one skill per line, such as navigate(sofa) or pick(apple). {feedback}"
CAMERA_NOTE = (
    "\n\nWith the instruction and with every message after it you get pictures from the robot's camera, each after a line "
    "saying what it shows. At a receptacle the first shows that receptacle and the objects on it or in it (inside a "
    "container only while the container is open); close-ups of parts of it follow where objects are small. At the start "
    "one picture shows the room from above."
)
FIND_IN_PICTURE = " The messages do not list the objects the robot sees: find them in the pictures."


@dataclass(frozen=True)
class Prompt:
    """A template and the fixed messages around it; `digest` names exactly what a run asked with."""

    template: str
    source: str = "default"

    @classmethod
    def load(cls, path: Path | None) -> Prompt:
        """The default prompt, or a user's template file, checked for unknown placeholders."""
        if path is None:
            return cls(DEFAULT_TEMPLATE)
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise LangbenchError(f"cannot read the prompt template ({exc.__class__.__name__})", path) from None
        prompt = cls(text, str(path))
        prompt.check(path)
        return prompt

    def check(self, where: Path | str) -> None:
        template = string.Template(self.template)
        if not template.is_valid():
            raise LangbenchError("invalid $-placeholder (write $$ for a literal dollar sign)", where)
        unknown = sorted(set(template.get_identifiers()) - set(PLACEHOLDERS))
        if unknown:
            raise LangbenchError(f"unknown placeholder ${unknown[0]}; known: {', '.join('$' + p for p in PLACEHOLDERS)}", where)

    @property
    def digest(self) -> str:
        fixed = "\n".join((self.template, INSTRUCTION, AFTER_FAILURE, AFTER_PLAN, AFTER_FORMAT_ERROR))
        return hashlib.sha256(fixed.encode()).hexdigest()

    def messages(self, episode: Episode, catalogue: Catalogue, camera: str = "", domain: Domain = DOMAIN) -> list[dict[str, str]]:
        """The system prompt rendered for this episode's house, then the instruction; `camera` is appended to the system prompt."""
        receptacles = [catalogue.receptacles[r.name] for r in episode.receptacles]
        containers = [r.noun for r in receptacles if r.opens]
        symbols = episode_symbols(episode)
        actions = [skill.teach for skill in domain.skills if entities(skill.kind(skill.named), symbols)]
        actions.append("STOP: end the episode")
        values = {
            "receptacles": ", ".join(r.noun for r in receptacles),
            "containers": ", ".join(containers) or "none",
            "objects": ", ".join(c.noun for c in catalogue.categories.values()),
            "actions": "\n".join(f"- {line}" for line in actions),
        }
        system = string.Template(self.template).safe_substitute(values) + camera
        return [{"role": "system", "content": system}, {"role": "user", "content": INSTRUCTION.format(instruction=episode.instruction)}]
