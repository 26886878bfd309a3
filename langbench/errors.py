"""The errors the library raises; only cli.py turns them into messages and exit codes."""

from __future__ import annotations

import enum
from pathlib import Path

DISTRIBUTION = "langbench-rearrangement"  # the name on PyPI ("langbench" there is another project); import and command stay langbench


def install_hint(extra: str) -> str:
    """The pip command that installs one of the optional extras, for the messages that need it."""
    return f"pip install '{DISTRIBUTION}[{extra}]'"


class LangbenchError(Exception):
    """A user-facing failure: bad input, a corrupt file, an impossible request.

    `where` names the place (file, file:line, shard, field) so that the message fits one line. An error can be
    rebuilt from itself, `type(error)(error)`, as Gymnasium's async vector env re-raises a worker's error, and
    keeps its message and place (pickling, the other half of that trip, keeps the attributes).
    """

    def __init__(self, message: str | LangbenchError, where: str | Path | None = None) -> None:
        if isinstance(message, LangbenchError):
            message, where = message.message, message.where if where is None else where
        self.message = message
        self.where = str(where) if where is not None else None
        super().__init__(self.__str__())

    def __str__(self) -> str:
        return f"{self.where}: {self.message}" if self.where else self.message


class TemplateError(LangbenchError):
    """A template file that cannot be loaded or grounded as written."""


class CatalogueError(LangbenchError):
    """A catalogue or house file that does not describe a valid world."""


class ShardError(LangbenchError):
    """A dataset directory, manifest or shard that is missing, corrupt or inconsistent."""


class GoalError(LangbenchError):
    """A goal expression that does not parse or names something unknown."""


class RejectionReason(str, enum.Enum):
    """Why an episode candidate was dropped, whichever stage dropped it; the value is the manifest's key for it."""

    # grounding: binding a template's placeholders in a house
    NO_CANDIDATES = "no_entity_fits_placeholder"
    NOT_IN_HOUSE = "chosen_receptacle_not_in_house"
    NO_NEIGHBOUR = "receptacle_has_no_neighbour"
    NO_DESCRIPTION = "no_unambiguous_description"
    # scenes: placing the objects, then settling them
    NO_ROOM = "no_room_on_receptacle"
    FELL = "fell_while_settling"
    TIPPED = "tipped_while_settling"
    MOVED = "moved_while_settling"
    # planning: the planner's verdict on the settled scene (planning.solve.Verdict.rejection)
    ALREADY_TRUE = "goal_true_at_start"
    UNSOLVABLE = "unsolvable"
    TOO_LONG = "plan_too_long"
    GOAL_TOO_LARGE = "goal_too_large"
    AMBIGUOUS_PLAN = "plan_not_replayable"
    # rederivation: a stored seed record that names no candidate of its split run (never counted in a manifest)
    BAD_SEED_RECORD = "seed record"


class Rejection(Exception):
    """An episode candidate that cannot become an episode; `reason` is counted in the manifest.

    Not a LangbenchError: rejections are the normal outcome of sampling, never shown as failures.
    """

    def __init__(self, reason: RejectionReason, detail: str = "") -> None:
        self.reason = reason
        self.detail = detail
        super().__init__(f"{reason.value}: {detail}" if detail else reason.value)


class AgentError(LangbenchError):
    """An agent under evaluation that failed: raised, exited, timed out or died; `agent_traceback` is its own code's traceback."""

    def __init__(self, message: str | LangbenchError, agent_traceback: str = "") -> None:
        super().__init__(message)
        self.agent_traceback = agent_traceback or getattr(message, "agent_traceback", "")


class ModelServerError(LangbenchError):
    """A language-model server that ends the whole run: bad credentials, an unknown model or endpoint, no server at all."""
