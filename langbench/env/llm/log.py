"""The run log of a language-model evaluation: `run.json` (the settings) and `trajectories.jsonl`.

One JSON line per finished episode, appended and flushed as each ends, so a killed run loses only
the episodes in flight; a torn last line is cut off when the log is reopened. Reopening a directory
with the same settings resumes (finished episodes are read back, not asked again); different
settings (model, protocol, prompt text, temperature, seed, variant, version) are refused, so one
directory never mixes two runs; the base URL may change (a local server restarted on another port).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import IO, Any

from langbench.errors import LangbenchError

RUN_FILE = "run.json"
TRAJECTORIES = "trajectories.jsonl"
REQUIRED = frozenset({"split", "episode_id", "success", "steps_taken", "format_errors", "prompt_tokens", "completion_tokens"})


RECORDED_ONLY = frozenset({"base_url", "prompt"})  # may change on resume: a server can move, a file be renamed


class RunLog:
    """Finished episodes by (split, episode id), and an append-only stream for the new ones."""

    def __init__(self, directory: Path, settings: dict[str, Any]) -> None:
        self.directory = directory
        try:
            directory.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise LangbenchError(f"cannot create the log directory ({exc.strerror})", directory) from None
        self._check_settings(directory / RUN_FILE, settings)
        self.finished = self._read(directory / TRAJECTORIES)
        self._stream: IO[str] = (directory / TRAJECTORIES).open("a", encoding="utf-8")

    @staticmethod
    def _check_settings(path: Path, settings: dict[str, Any]) -> None:
        if path.exists():
            try:
                recorded = json.loads(path.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                raise LangbenchError("not a langbench run file; use another --log-dir", path) from None
            changed = sorted(key for key in settings.keys() | recorded.keys() if key not in RECORDED_ONLY and settings.get(key) != recorded.get(key))
            if changed:
                key = changed[0]
                raise LangbenchError(f"this log directory holds a run with {key}={recorded.get(key)!r}, not {settings.get(key)!r}; "
                                     "use another --log-dir to evaluate other settings", path.parent)
            return
        temporary = path.with_suffix(".json.tmp")
        temporary.write_text(json.dumps(settings, indent=2, sort_keys=True) + "\n", encoding="utf-8")
        os.replace(temporary, path)

    @staticmethod
    def _read(path: Path) -> dict[tuple[str, str], dict[str, Any]]:
        finished: dict[tuple[str, str], dict[str, Any]] = {}
        if not path.exists():
            return finished
        good = 0
        with path.open("rb") as stream:
            for number, line in enumerate(stream, start=1):
                try:
                    record = json.loads(line) if line.endswith(b"\n") else None
                except ValueError:
                    record = None
                if not isinstance(record, dict) or not REQUIRED <= record.keys():
                    if stream.read(1):
                        raise LangbenchError("not a trajectory record; use another --log-dir", f"{path}:{number}")
                    break  # the torn last line of a killed run
                finished[(record["split"], record["episode_id"])] = record
                good += len(line)
        with path.open("r+b") as stream:
            stream.truncate(good)
        return finished

    def append(self, record: dict[str, Any]) -> None:
        self._stream.write(json.dumps(record, sort_keys=True) + "\n")
        self._stream.flush()

    def close(self) -> None:
        self._stream.close()
