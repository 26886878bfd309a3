"""The log of an evaluation, any agent's: `run.json` (its settings) and `trajectories.jsonl` (one record per episode).

One JSON line per finished episode (runs/trajectory.py), appended and flushed as each ends, so a killed
run loses only the episodes in flight; a torn last line is cut off when the log is reopened. Reopening
a directory with the same settings resumes (finished episodes are read back, not played again);
different settings (agent, options, model, prompt text, variant, version) are refused, so one
directory never mixes two runs, and so is another dataset: `run.json` keeps a digest per split, and a
split evaluated before must have the same one (a split not evaluated before is added). What only
describes the run (where the data or the server is, the episode limit) may change on resume, and a
directory in which no episode finished (a refused first request) locks nothing. A run that gives its
command-line options (`evaluate --agent llm`) gets them at the top of run.json, in the form `evaluate
--config` reads, with the settings above (and what the run spent) under `recorded`.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

from pydantic import ValidationError

from langbench.runs.trajectory import TrajectoryRecord
from langbench.episodes.shards import read_manifest
from langbench.episodes.reader import exported_manifest
from langbench.errors import LangbenchError
from langbench.files import atomic_write

RUN_FILE = "run.json"
TRAJECTORIES = "trajectories.jsonl"
DATASET = "dataset"  # split -> digest of its shards
RECORDED = "recorded"  # with options: the key of run.json that holds the settings, not an option
SPENT = "spent"  # what the run sent, read from the cache and spent: recorded, never compared
RECORDED_ONLY = frozenset({"base_url", "prompt", "data", "max_episodes", DATASET, SPENT})  # may change on resume

Key = tuple[str, str, int]


def split_digest(directory: Path) -> str:
    """sha256 over a split's manifest identity: its name, seed, version and every shard's sha256."""
    manifest = exported_manifest(directory) or read_manifest(directory)
    text = "\n".join([manifest.split, str(manifest.seed), manifest.langbench_version, *(s.sha256 for s in manifest.shards)])
    return hashlib.sha256(text.encode()).hexdigest()


class RunLog:
    """Finished episodes by (split, episode id, repeat), and an append-only stream for the new ones."""

    def __init__(self, directory: Path, settings: dict[str, Any], options: dict[str, Any] | None = None) -> None:
        self.directory = directory
        try:
            directory.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise LangbenchError(f"cannot create the log directory ({exc.strerror})", directory) from None
        self.finished = {record.key: record for record in _read(directory / TRAJECTORIES, truncate=True)}
        locks = any(record.gave_up is None for record in self.finished.values())  # no finished episode: nothing to keep
        self.settings = self._check_settings(directory / RUN_FILE, settings) if locks else settings
        self.options = options
        self._write({})
        self._stream: IO[str] = (directory / TRAJECTORIES).open("a", encoding="utf-8")

    @staticmethod
    def _check_settings(path: Path, settings: dict[str, Any]) -> dict[str, Any]:
        if not path.exists():
            return settings
        recorded = _settings_part(read_written(path.parent))
        changed = sorted(key for key in settings.keys() | recorded.keys() if key not in RECORDED_ONLY and settings.get(key) != recorded.get(key))
        if changed:
            key = changed[0]
            raise LangbenchError(f"this log directory holds a run with {key}={recorded.get(key)!r}, not {settings.get(key)!r}; "
                                 "use another --log-dir to evaluate other settings", path.parent)
        before, now = recorded.get(DATASET, {}), settings.get(DATASET, {})
        other = next((split for split in now if split in before and before[split] != now[split]), None)
        if other is not None:
            raise LangbenchError(f"this log directory holds a run over another {other!r} split (its shards differ); "
                                 "use another --log-dir", path.parent)
        return {**recorded, **settings, DATASET: {**before, **now}}

    def _write(self, totals: dict[str, Any]) -> None:
        settings = {**self.settings, SPENT: dict(totals)} if totals else self.settings
        written = settings if self.options is None else {**self.options, RECORDED: settings}
        atomic_write(self.directory / RUN_FILE, (json.dumps(written, indent=2, sort_keys=True) + "\n").encode())

    def append(self, record: TrajectoryRecord) -> None:
        self._stream.write(record.line() + "\n")
        self._stream.flush()

    def close(self, totals: dict[str, Any] | None = None) -> None:
        """Close the stream; `totals` (what the run spent) go into run.json."""
        self._stream.close()
        if totals:
            self._write(totals)


def _settings_part(written: dict[str, Any]) -> dict[str, Any]:
    """The settings of a run.json, whether it has options at its top (under `recorded`) or not."""
    recorded = written.get(RECORDED)
    return recorded if isinstance(recorded, dict) else written


def read_written(directory: Path) -> dict[str, Any]:
    """A run directory's run.json as written; one line naming the file when it is missing or not a run file."""
    path = directory / RUN_FILE
    try:
        recorded = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise LangbenchError("no run.json: not a run directory written by evaluate --log-dir", directory) from None
    except (OSError, ValueError):
        raise LangbenchError("not a langbench run file; use another --log-dir", path) from None
    if not isinstance(recorded, dict):
        raise LangbenchError("not a langbench run file; use another --log-dir", path)
    return recorded


def read_settings(directory: Path) -> dict[str, Any]:
    """A run's settings: the options at the top of run.json (if any), the recorded settings over them."""
    written = read_written(directory)
    options = {key: value for key, value in written.items() if key != RECORDED} if isinstance(written.get(RECORDED), dict) else {}
    return {**options, **_settings_part(written)}


def read_records(directory: Path) -> list[TrajectoryRecord]:
    """Every finished record of a run directory (a torn last line is left out)."""
    return list(_read(directory / TRAJECTORIES, truncate=False))


def _read(path: Path, truncate: bool) -> Iterator[TrajectoryRecord]:
    """The records of a log; a bad line is one error naming file:line, except a torn last line (no newline), which is dropped.

    A play (split, episode, repeat) is logged once: a repeated one would count the episode again, so it is refused.
    """
    if not path.exists():
        return
    good = 0
    seen: set[Key] = set()
    with path.open("rb") as stream:
        for number, line in enumerate(stream, start=1):
            if not line.endswith(b"\n"):
                break  # the torn last line of a killed run
            try:
                record = TrajectoryRecord.model_validate_json(line)
            except ValidationError as exc:
                error = exc.errors()[0]
                field = ".".join(str(part) for part in error["loc"])
                detail = f"{field}: {error['msg']}" if field else error["msg"]
                raise LangbenchError(f"not a trajectory record ({detail}); use another --log-dir", f"{path}:{number}") from None
            if record.key in seen:
                raise LangbenchError(f"repeats the record of split {record.split}, episode {record.episode_id}, repeat {record.repeat} "
                                     "(a log holds each play once); use another --log-dir", f"{path}:{number}")
            seen.add(record.key)
            good += len(line)
            yield record
    if truncate:
        with path.open("r+b") as stream:
            stream.truncate(good)
