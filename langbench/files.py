"""Reading inputs with bounds, writing outputs safely: regular files only, one file or a whole directory written aside then renamed.

`open_regular` and `read_regular` read only regular files: a FIFO, a device (a symlink to /dev/zero)
or a socket is refused from its stat, before it is opened, so no reader hangs or reads forever.

`written_aside` is the file-level protocol: a temporary sibling, flushed, renamed over the target;
`atomic_write` writes bytes through it.
`output_directory` is the directory-level one, for every command whose output is a directory
(export, export-pddl, import-llarp, report): the command builds its files in a staging directory
beside OUT; only when all of them are written are they moved into OUT, one rename each. OUT keeps a
record of the files the command wrote (`.langbench-output.json`), so a rerun replaces exactly those,
removes those of its earlier run it no longer writes, and leaves everything else alone (`.git`,
`.gitattributes`, a user's own files). A non-empty OUT that holds no record of the same command (VCS
metadata such as `.git` does not count) is refused in one line: it is someone's data.
`writer_lock` keeps a second generate out of a split directory, and a second train out of a run.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import stat
from collections.abc import Iterator
from typing import BinaryIO
from pathlib import Path, PurePosixPath

import orjson

from langbench.errors import LangbenchError

OUTPUT_RECORD = ".langbench-output.json"
NOT_CONTENT = frozenset({".git", ".gitattributes", ".gitignore", ".hg", ".hgignore", ".svn"})  # a fresh clone's metadata


_KINDS = ((stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
          (stat.S_ISSOCK, "a socket"), (stat.S_ISDIR, "a directory"))


def _kind(mode: int) -> str:
    return next((name for test, name in _KINDS if test(mode)), "not a regular file")


def regular_size(path: Path) -> int:
    """The size of a regular file, from its stat alone; LangbenchError for a FIFO, device, socket or directory.

    FileNotFoundError passes through, for callers that say "missing" in their own words.
    """
    status = os.stat(path)  # follows symlinks: a link to /dev/zero is a character device
    if not stat.S_ISREG(status.st_mode):
        raise LangbenchError(f"is {_kind(status.st_mode)}, not a regular file; only regular files are read", path)
    return status.st_size


def open_regular(path: Path) -> BinaryIO:
    """Open a regular file for binary reading; anything else is refused before it is opened (LangbenchError)."""
    regular_size(path)
    descriptor = os.open(path, os.O_RDONLY | os.O_NONBLOCK)  # never blocks, should it have become a FIFO since
    if not stat.S_ISREG(os.fstat(descriptor).st_mode):
        os.close(descriptor)
        raise LangbenchError("is not a regular file; only regular files are read", path)
    return os.fdopen(descriptor, "rb")


def read_regular(path: Path, limit: int) -> bytes:
    """The bytes of a regular file of at most `limit` bytes; LangbenchError for a larger or irregular one."""
    with open_regular(path) as handle:
        data = handle.read(limit + 1)
    if len(data) > limit:
        raise LangbenchError(f"larger than {limit:,} bytes: not a file this reader expects", path)
    return data


@contextlib.contextmanager
def written_aside(path: Path) -> Iterator[Path]:
    """Yield a temporary sibling of `path` to write; when the body returns it is flushed to disk and renamed over `path`.

    The one "write aside, then rename" protocol: readers never see half a file. The temporary name
    ends in `path`'s suffix, for writers that choose the format by it (a PNG). A failed write (full
    disk, read-only directory) removes the temporary file and raises a LangbenchError naming `path`.
    """
    temporary = path.with_name(f".{path.name}.tmp-{os.getpid()}{path.suffix}")
    try:
        yield temporary
        with open(temporary, "rb") as handle:
            os.fsync(handle.fileno())
        os.replace(temporary, path)
    except OSError as exc:
        raise LangbenchError(f"cannot write this file ({exc.strerror or exc})", path) from None
    finally:
        with contextlib.suppress(OSError):
            temporary.unlink(missing_ok=True)


def atomic_write(path: Path, data: bytes) -> None:
    """Write `data` to `path` through `written_aside`: readers never see half a file."""
    with written_aside(path) as temporary:
        temporary.write_bytes(data)


def inside(root: Path, relative: str) -> Path:
    """`root / relative` for a file a command writes under its output; LangbenchError when the path would leave
    root (absolute, or through '..'). Readers already hold ids and split names to their forms (episodes/names.py):
    this is the writers' own guard."""
    path = PurePosixPath(relative)
    if not path.parts or path.is_absolute() or ".." in path.parts:
        raise LangbenchError(f"{relative!r} would be written outside the output directory", root)
    return root / path


def process_alive(pid: int) -> bool:
    """Whether process `pid` still exists (signal 0 checks without sending; on Windows it would send Ctrl-C)."""
    if os.name == "nt":
        return True  # there a pool worker's watch of its parent (pipeline/executors.py) is the only test
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


@contextlib.contextmanager
def writer_lock(path: Path, command: str) -> Iterator[None]:
    """One `command` writing an output at a time: the lock file `path` holds the writer's pid, a dead one's is taken over."""
    for _ in range(2):
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
            break
        except FileExistsError:
            try:
                holder = int(path.read_text().strip() or 0)
            except (OSError, ValueError):
                holder = 0
            if holder and process_alive(holder):
                raise LangbenchError(
                    f"another langbench {command} (pid {holder}) is writing here; remove {path.name} if it is not", path.parent
                ) from None
            path.unlink(missing_ok=True)
        except OSError as exc:
            raise LangbenchError(f"cannot write here ({exc.strerror})", path.parent) from None
    else:
        raise LangbenchError("cannot take the lock", path)
    try:
        try:
            os.write(fd, str(os.getpid()).encode())
        finally:
            os.close(fd)
    except OSError as exc:
        path.unlink(missing_ok=True)
        raise LangbenchError(f"cannot write here ({exc.strerror})", path) from None
    try:
        yield
    finally:
        path.unlink(missing_ok=True)


def earlier_output(out: Path, command: str) -> frozenset[str]:
    """The files an earlier `command` wrote into OUT (relative POSIX paths); empty for an absent or empty OUT.

    LangbenchError when OUT is not a directory, or holds content and no record of `command`.
    """
    if not out.exists():
        return frozenset()
    if not out.is_dir():
        raise LangbenchError(f"exists and is not a directory; choose another output for {command}", out)
    try:
        record = orjson.loads((out / OUTPUT_RECORD).read_bytes())
    except FileNotFoundError:
        record = None
    except (OSError, orjson.JSONDecodeError) as exc:
        raise LangbenchError(f"{OUTPUT_RECORD} is unreadable ({exc}); remove it or choose another output", out) from None
    if isinstance(record, dict) and record.get("command") == command and isinstance(record.get("files"), list):
        names = [PurePosixPath(str(name)) for name in record["files"]]
        return frozenset(str(name) for name in names if name.parts and not name.is_absolute() and ".." not in name.parts)
    content = sorted(entry.name for entry in out.iterdir() if entry.name not in NOT_CONTENT)
    if content:
        other = f"written by langbench {record['command']}" if isinstance(record, dict) and "command" in record else "not an earlier output of it"
        raise LangbenchError(f"holds files ({content[0]}, ...) {other}; {command} replaces only its own earlier output: "
                             "choose another directory or empty it", out)
    return frozenset()


def _written(staging: Path) -> list[str]:
    return sorted(path.relative_to(staging).as_posix() for path in staging.rglob("*") if not path.is_dir())


def _install(staging: Path, out: Path, command: str, earlier: frozenset[str]) -> None:
    """Move the staged files into OUT, then drop the earlier run's files not written again; the record covers every step."""
    written = _written(staging)
    for name in written:
        if name not in earlier and (out / name).exists():
            raise LangbenchError(f"{name} is there and an earlier {command} did not write it; it is left alone: "
                                 "move it away or choose another directory", out)
    out.mkdir(parents=True, exist_ok=True)
    record = {"command": command, "files": sorted(earlier.union(written))}
    atomic_write(out / OUTPUT_RECORD, orjson.dumps(record, option=orjson.OPT_INDENT_2) + b"\n")
    for name in written:
        (out / name).parent.mkdir(parents=True, exist_ok=True)
        os.replace(staging / name, out / name)
    for name in sorted(earlier.difference(written)):
        (out / name).unlink(missing_ok=True)
        for parent in (out / name).parents:
            if parent == out or not parent.is_relative_to(out):
                break
            with contextlib.suppress(OSError):
                parent.rmdir()  # only when empty: a user's file keeps its folder
    record["files"] = written
    atomic_write(out / OUTPUT_RECORD, orjson.dumps(record, option=orjson.OPT_INDENT_2) + b"\n")


@contextlib.contextmanager
def output_directory(out: Path, command: str) -> Iterator[Path]:
    """Yield an empty staging directory to build `command`'s output in; on success its files replace those of OUT.

    Refuses (LangbenchError, before anything is built) an OUT that is a file or that holds content and no
    record of an earlier `command`. When the body raises, OUT is untouched and the staging directory removed.
    Use it as `with output_directory(out, "report") as staging: write files under staging`.
    """
    out = Path(os.path.abspath(out))
    earlier = earlier_output(out, command)
    staging = out.with_name(f".{out.name}.{command}-tmp-{os.getpid()}")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        shutil.rmtree(staging, ignore_errors=True)
        staging.mkdir()
    except OSError as exc:
        raise LangbenchError(f"cannot write the output here ({exc.strerror})", exc.filename or out) from None
    try:
        yield staging
        _install(staging, out, command, earlier)
    except OSError as exc:
        raise LangbenchError(f"cannot write the output ({exc.strerror})", exc.filename or out) from None
    finally:
        shutil.rmtree(staging, ignore_errors=True)
