"""The errors the library raises; only cli.py turns them into messages and exit codes."""

from __future__ import annotations

from pathlib import Path


class LangbenchError(Exception):
    """A user-facing failure: bad input, a corrupt file, an impossible request.

    `where` names the place (file, file:line, shard, field) so that the message fits one line.
    """

    def __init__(self, message: str, where: str | Path | None = None) -> None:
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


class Rejection(Exception):
    """An episode candidate that cannot become an episode; `reason` is counted in the manifest.

    Not a LangbenchError: rejections are the normal outcome of sampling, never shown as failures.
    """

    def __init__(self, reason: "object", detail: str = "") -> None:
        self.reason = reason
        self.detail = detail
        super().__init__(f"{reason}: {detail}" if detail else str(reason))


class ModelServerError(LangbenchError):
    """A language-model server that ends the whole run: bad credentials, an unknown model or endpoint, no server at all."""
