"""The log of an evaluation, any player's: `run.json` (its spec, runs/spec.py) and `trajectories.jsonl` (one record per play).

One JSON line per finished episode (runs/trajectory.py), appended and flushed as each ends, so a killed
run loses only the episodes in flight; a torn last line is cut off when the log is reopened. Reopening
a directory with the same settings resumes (finished episodes are read back, not played again);
a different spec (agent, model, prompt text, variant, repeats, version) is refused, so one
directory never mixes two runs, and so is another dataset: `run.json` keeps a digest per split, and a
split evaluated before must have the same one (a split not evaluated before is added). What only
describes the run (where the data or the server is, the episode limit) may change on resume, and a
directory in which no episode finished (a refused first request) locks nothing. The command-line
options go at the top of run.json, in the form `evaluate --config` reads, the spec (and what the run
spent) under `recorded`. Camera frames go under frames/, each once.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

from pydantic import ValidationError

from langbench.runs.trajectory import FRAMES_DIR, TrajectoryRecord
from langbench.episodes.shards import read_manifest
from langbench.episodes.reader import exported_manifest
from langbench.errors import LangbenchError
from langbench.files import atomic_write, inside
from langbench.runs.spec import RunFile, RunSpec

RUN_FILE = "run.json"
TRAJECTORIES = "trajectories.jsonl"

Key = tuple[str, str, int]


def split_digest(directory: Path) -> str:
    """sha256 over a split's manifest identity: its name, seed, version and every shard's sha256."""
    manifest = exported_manifest(directory) or read_manifest(directory)
    text = "\n".join([manifest.split, str(manifest.seed), manifest.langbench_version, *(s.sha256 for s in manifest.shards)])
    return hashlib.sha256(text.encode()).hexdigest()


class RunLog:
    """Finished episodes by (split, episode id, repeat), and an append-only stream for the new ones."""

    def __init__(self, directory: Path, spec: RunSpec, options: dict[str, Any] | None = None) -> None:
        self.directory = directory
        try:
            directory.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise LangbenchError(f"cannot create the log directory ({exc.strerror})", directory) from None
        self.finished = {record.key: record for record in _read(directory / TRAJECTORIES, truncate=True)}
        locks = any(record.gave_up is None for record in self.finished.values())  # no finished episode: nothing to keep
        self.spec = self._check(directory, spec) if locks else spec
        self.options = options or {}
        self._write()
        self._stream: IO[str] = (directory / TRAJECTORIES).open("a", encoding="utf-8")

    @staticmethod
    def _check(directory: Path, spec: RunSpec) -> RunSpec:
        if not (directory / RUN_FILE).exists():
            return spec
        recorded = read_run(directory).spec
        now, before = spec.compared(), recorded.compared()
        changed = sorted(key for key in now.keys() | before.keys() if now.get(key) != before.get(key))
        if changed:
            key = changed[0]
            raise LangbenchError(f"this log directory holds a run with {key}={before.get(key)!r}, not {now.get(key)!r}; "
                                 "use another --log-dir to evaluate other settings", directory)
        other = next((split for split in spec.dataset if split in recorded.dataset and recorded.dataset[split] != spec.dataset[split]), None)
        if other is not None:
            raise LangbenchError(f"this log directory holds a run over another {other!r} split (its shards differ); "
                                 "use another --log-dir", directory)
        return spec.model_copy(update={"dataset": {**recorded.dataset, **spec.dataset}})

    def _write(self) -> None:
        written = RunFile(options=self.options, spec=self.spec).written()
        atomic_write(self.directory / RUN_FILE, (json.dumps(written, indent=2, sort_keys=True) + "\n").encode())

    def append(self, record: TrajectoryRecord) -> None:
        self._stream.write(record.line() + "\n")
        self._stream.flush()

    def close(self, spent: dict[str, Any] | None = None) -> None:
        """Close the stream; `spent` (what a language-model run sent and spent) goes into run.json."""
        self._stream.close()
        if spent:
            self.spec = self.spec.model_copy(update={"spent": dict(spent)})
            self._write()


def save_frames(log_dir: Path, split: str, episode_id: str, frames: dict[str, bytes]) -> None:
    """Write an episode's camera frames once each, atomically (temporary file, then rename), under the log's frames/."""
    if not frames:
        return
    directory = inside(log_dir, f"{FRAMES_DIR}/{split}/{episode_id}")
    try:
        directory.mkdir(parents=True, exist_ok=True)
        for name, data in frames.items():
            path = directory / f"{name}.png"
            if not path.exists():
                atomic_write(path, data)
    except OSError as exc:
        raise LangbenchError(f"cannot write the episode's frames ({exc.strerror})", directory) from None


def read_run(directory: Path) -> RunFile:
    """A run directory's run.json; one line naming the file when it is missing or not a run file."""
    path = directory / RUN_FILE
    try:
        written = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise LangbenchError("no run.json: not a run directory written by evaluate --log-dir", directory) from None
    except (OSError, ValueError):
        raise LangbenchError("not a langbench run file; use another --log-dir", path) from None
    if not isinstance(written, dict):
        raise LangbenchError("not a langbench run file; use another --log-dir", path)
    try:
        return RunFile.parse(written)
    except ValidationError as exc:
        raise LangbenchError(f"not a langbench run file ({_first_error(exc)}); use another --log-dir", path) from None


def _first_error(exc: ValidationError) -> str:
    error = exc.errors()[0]
    field = ".".join(str(part) for part in error["loc"])
    return f"{field}: {error['msg']}" if field else error["msg"]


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
                raise LangbenchError(f"not a trajectory record ({_first_error(exc)}); use another --log-dir", f"{path}:{number}") from None
            if record.key in seen:
                raise LangbenchError(f"repeats the record of split {record.split}, episode {record.episode_id}, repeat {record.repeat} "
                                     "(a log holds each play once); use another --log-dir", f"{path}:{number}")
            seen.add(record.key)
            good += len(line)
            yield record
    if truncate:
        with path.open("r+b") as stream:
            stream.truncate(good)
