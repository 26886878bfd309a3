"""Where an agent's process runs: sealed off from the evaluator's files, processes and network, and bounded.

Sealed (the default wherever the kernel allows it), the agent runs under bubblewrap (`bwrap`,
Debian's `bubblewrap`, the sandbox Flatpak uses): in its own user, mount, PID, IPC, UTS and network
namespaces, it sees the Python installation, langbench's package and its own module read-only, a
private /tmp, a /proc of its own processes only, and nothing else: not the dataset, not the
evaluator's working directory or command line, no network unless asked. Unsealed, it runs as the
same user beside us (what `sealed: false` records). Either way it is the leader of its own process
group and, where one can be made, of its own pids cgroup (both killed whole at the end), with its
address space (`memory`) and process count bounded, and the evaluator makes itself non-dumpable so
its memory cannot be read through /proc by another process of its user.
"""

from __future__ import annotations

import ctypes
import enum
import functools
import importlib.machinery
import itertools
import os
import resource
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import langbench
from langbench.errors import LangbenchError
from langbench.resources import resource_dir

DEFAULT_MEMORY = 4 << 30  # bytes of address space an agent's process may map (--agent-memory)
MAX_PROCESSES = 512  # processes and threads an agent may run at once, sealed (RLIMIT_NPROC)
PR_SET_DUMPABLE = 4
SYSTEM_DIRECTORIES = ("/usr", "/bin", "/sbin", "/lib", "/lib32", "/lib64")
NETWORK_FILES = ("/etc/resolv.conf", "/etc/hosts", "/etc/nsswitch.conf", "/etc/ssl", "/etc/ca-certificates")


class Seal(enum.Enum):
    """Whether to seal the agent: where possible (AUTO), or refuse to run unsealed (REQUIRED), or never (OFF)."""

    AUTO = "auto"
    REQUIRED = "required"
    OFF = "off"


@dataclass(frozen=True)
class Containment:
    """How an agent's process is run: sealed or not, with or without network, within what bounds."""

    seal: Seal = Seal.AUTO
    network: bool = False
    memory: int = DEFAULT_MEMORY
    processes: int = MAX_PROCESSES
    hidden: tuple[Path, ...] = ()  # never shown, even inside a directory the agent sees (the dataset, the log)


@dataclass(frozen=True)
class Launch:
    """The command that starts the worker, where, with what environment, and whether it is sealed."""

    argv: list[str]
    cwd: str
    env: dict[str, str] | None
    sealed: bool


@functools.cache
def unsealable() -> str | None:
    """Why this machine cannot seal an agent (no bwrap, or the kernel refuses the namespaces), or None if it can."""
    bwrap = shutil.which("bwrap")
    if bwrap is None:
        return "bubblewrap (bwrap) is not installed (Debian: apt-get install bubblewrap)"
    probe = [bwrap, *_namespaces(network=False), *_python_view(), "--", sys.executable, "-S", "-c", ""]
    try:
        done = subprocess.run(probe, stdin=subprocess.DEVNULL, capture_output=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"bwrap could not run ({exc})"
    if done.returncode:
        return f"the kernel refused bwrap's namespaces ({(done.stderr.decode(errors='replace').strip().splitlines() or ['?'])[-1]})"
    return None


def _namespaces(network: bool) -> list[str]:
    own = ["--unshare-user", "--unshare-pid", "--unshare-ipc", "--unshare-uts", "--unshare-cgroup-try",
           "--uid", "65534", "--gid", "65534", "--die-with-parent", "--new-session"]
    return own if network else [*own, "--unshare-net"]


def _python_view() -> list[str]:
    """The system libraries and the Python installation read-only, a fresh /proc, /dev and /tmp."""
    args: list[str] = ["--proc", "/proc", "--dev", "/dev", "--tmpfs", "/tmp"]  # first: a Python installation under /tmp is bound over it
    for directory in SYSTEM_DIRECTORIES:
        if os.path.islink(directory):
            args += ["--symlink", os.readlink(directory), directory]
        elif os.path.isdir(directory):
            args += ["--ro-bind", directory, directory]
    for prefix in sorted({sys.base_prefix, sys.prefix, sys.exec_prefix, sys.base_exec_prefix}):
        args += ["--ro-bind", prefix, prefix]
    return args


def agent_home(spec: str) -> tuple[Path, list[Path]]:
    """The directory on the path that holds the agent's top-level module, and the directories of it the agent sees.

    Found as `python -m` would (the current directory first) without importing anything: a package's
    directory, or the directory of a single-file module (its neighbours may be imported too).
    """
    top = spec.partition(":")[0].partition(".")[0]
    found = importlib.machinery.PathFinder.find_spec(top, [os.getcwd(), *(entry or os.getcwd() for entry in sys.path)])
    if found is None:
        raise LangbenchError(f"cannot load agent {spec!r}: no module named {top!r} in the current directory or on the path")
    if found.submodule_search_locations:
        shown = [Path(location).resolve() for location in found.submodule_search_locations]
        return shown[0].parent, shown
    if not found.origin or not os.path.isfile(found.origin):
        raise LangbenchError(f"cannot load agent {spec!r}: {top!r} is a built-in module, not an agent")
    home = Path(found.origin).resolve().parent
    return home, [home]


def _resources() -> list[Path]:
    """The catalogue and templates langbench reads, file by file (in a checkout, data/ also holds generated datasets)."""
    data = resource_dir("data")
    return [resource_dir("templates"), *sorted(path for path in data.iterdir() if path.is_file())]


def launch(spec: str, worker: Sequence[str], containment: Containment) -> Launch:
    """How to start the worker for `spec`: under bwrap when sealing is possible (and not OFF), else as a plain child."""
    reason = unsealable() if containment.seal is not Seal.OFF else "--no-seal"
    if reason is not None:
        if containment.seal is Seal.REQUIRED:
            raise LangbenchError(f"--sealed: this machine cannot seal the agent: {reason}")
        root, _ = agent_home(spec)  # a fresh interpreter: the agent's directory reaches its path only through PYTHONPATH
        env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(root), os.environ.get("PYTHONPATH")]))}
        return Launch([sys.executable, *worker], os.getcwd(), env, False)
    root, shown = agent_home(spec)
    package = Path(langbench.__file__).resolve().parent
    visible = [*shown, package, *_resources()]
    args = [shutil.which("bwrap") or "bwrap", *_namespaces(containment.network), *_python_view()]
    for path in visible:
        args += ["--ro-bind", str(path), str(path)]
    if containment.network:
        for path in NETWORK_FILES:
            args += ["--ro-bind-try", path, path]
    for hidden in sorted({path.resolve() for path in containment.hidden if path.exists()}):
        if any(hidden.is_relative_to(path) for path in visible):  # the dataset beside the agent: an empty directory there
            args += ["--tmpfs", str(hidden)] if hidden.is_dir() else ["--ro-bind", "/dev/null", str(hidden)]
    path = os.pathsep.join(dict.fromkeys([str(root), str(package.parent)]))
    env = {"PATH": "/usr/bin:/bin", "HOME": "/tmp", "LANG": "C.UTF-8", "PYTHONPATH": path, "PYTHONDONTWRITEBYTECODE": "1"}
    args += ["--clearenv", *(item for key, value in env.items() for item in ("--setenv", key, value)), "--chdir", str(root)]
    return Launch([*args, "--", sys.executable, *worker], "/", env, True)


def bounded(containment: Containment, sealed: bool) -> Callable[[], None]:
    """What the child runs before exec: its address space and processes bounded, no core dumps.

    RLIMIT_NPROC counts every process and thread of the user: sealed, that is the agent's own user
    namespace; unsealed, the user's processes already running are added (root is exempt from it).
    """
    processes = containment.processes + (0 if sealed else _user_tasks())

    def limit() -> None:
        for kind, value in ((resource.RLIMIT_AS, containment.memory), (resource.RLIMIT_NPROC, processes), (resource.RLIMIT_CORE, 0)):
            hard = resource.getrlimit(kind)[1]
            value = value if hard == resource.RLIM_INFINITY else min(value, hard)  # never above what we may set
            resource.setrlimit(kind, (value, value))

    return limit


def _user_tasks() -> int:
    """The processes and threads our user runs now, as RLIMIT_NPROC counts them."""
    count, uid = 0, os.getuid()
    for entry in os.scandir("/proc"):
        try:
            if entry.name.isdigit() and entry.stat().st_uid == uid:
                count += len(os.listdir(f"/proc/{entry.name}/task"))
        except OSError:  # it ended while we counted
            continue
    return count


class PidsCgroup:
    """A pids cgroup of the agent's own, where we may make one: its process count bounded, all of it killed at the end.

    Unlike a process group, which `setsid` leaves, and RLIMIT_NPROC, which root is exempt from, a
    cgroup holds every descendant. Made under the cgroup v1 pids hierarchy, or under ours in cgroup v2
    when the pids controller is delegated to it; elsewhere `create` gives None and the rlimits stand alone.
    """

    def __init__(self, path: Path) -> None:
        self.path = path

    @classmethod
    def create(cls, limit: int) -> PidsCgroup | None:
        for parent in _pids_parents():
            _sweep(parent)
            path = parent / f"{PREFIX}{os.getpid()}-{next(_COUNTER)}"
            try:
                path.mkdir()
            except OSError:
                continue
            try:
                (path / "pids.max").write_text(str(limit))
                return cls(path)
            except OSError:
                path.rmdir()
        return None

    def join(self) -> None:
        """Move the calling process in (from the child, before it runs anything)."""
        (self.path / "cgroup.procs").write_text(str(os.getpid()))

    def kill(self) -> None:
        """SIGKILL everything in it until it is empty (a bounded number of rounds)."""
        for _ in range(100):
            try:
                pids = [int(pid) for pid in (self.path / "cgroup.procs").read_text().split()]
            except OSError:
                return
            if not pids:
                return
            for pid in pids:
                try:
                    os.kill(pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
            time.sleep(0.01)

    def remove(self) -> None:
        """Remove it once empty (its last processes may take a moment to be reaped)."""
        for _ in range(100):
            try:
                self.path.rmdir()
                return
            except FileNotFoundError:
                return
            except OSError:  # killed processes not yet reaped by whoever inherited them: swept by a later create
                self.kill()
                time.sleep(0.01)


_COUNTER = itertools.count()
PREFIX = "langbench-agent-"


def _sweep(parent: Path) -> None:
    """Remove the empty cgroups of evaluators that have ended (an agent's last processes were reaped after it stopped waiting)."""
    try:
        stale = [path for path in parent.glob(f"{PREFIX}*") if not Path(f"/proc/{path.name[len(PREFIX):].partition('-')[0]}").exists()]
    except OSError:
        return
    for path in stale:
        try:
            path.rmdir()  # refused while anything is still in it
        except OSError:
            continue


def _pids_parents() -> list[Path]:
    """Where a pids cgroup of ours could go: our cgroup in the v1 pids hierarchy, or our v2 cgroup."""
    parents = []
    try:
        lines = Path("/proc/self/cgroup").read_text().splitlines()
    except OSError:
        return []
    for line in lines:
        _, controllers, path = line.split(":", 2)
        if "pids" in controllers.split(","):
            parents.append(Path("/sys/fs/cgroup/pids") / path.lstrip("/"))
        elif controllers == "" and Path("/sys/fs/cgroup/cgroup.controllers").exists():
            parents.append(Path("/sys/fs/cgroup") / path.lstrip("/"))
    return parents


def make_undumpable() -> None:
    """PR_SET_DUMPABLE 0: a process of the same user can no longer ptrace us or read our /proc/self/mem."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_DUMPABLE, 0, 0, 0, 0)
    except (OSError, AttributeError):  # not Linux: nothing to set
        pass
