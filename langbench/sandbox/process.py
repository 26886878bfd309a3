"""A user's agent in its own process: it sees its observation and info, never the evaluator's memory or files.

An agent given as `module:Class` could otherwise walk `gc.get_objects()` or the caller's stack
frames to the Episode and replay its plan. Here the class is imported and run in a fresh interpreter
(sandbox/worker.py), sealed where the kernel allows (sandbox/seal.py: its own namespaces, no dataset,
no network), bounded in memory and processes, and killed with its whole process group at the end.
The two processes exchange data only, JSON frames over two pipes (sandbox/wire.py), one answer per
call, and every answer is checked here before it is believed (`read_reply`): nothing an agent sends
can run code in the evaluator.

The same boundary bounds every call in time (`step_timeout`), turns `sys.exit` inside the agent
into an agent error, keeps the agent's `print` off our stdout (the child's stdout is its stderr),
and leaves the evaluator's observation and info untouched whatever the agent does to its copies.
"""

from __future__ import annotations

import enum
import fcntl
import importlib
import inspect
import json
import os
import signal
import subprocess
import sys
import threading
import weakref
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from langbench.sandbox import wire
from langbench.sandbox.seal import Containment, PidsCgroup, bounded, launch, make_undumpable
from langbench.errors import AgentError, LangbenchError

DEFAULT_STEP_TIMEOUT = 60.0  # seconds one reset() or act() may take
LOAD_TIMEOUT = 120.0  # seconds importing and building the agent may take (a model may load then), at least
WORKER = ("-m", "langbench.sandbox.worker")


class Call(enum.Enum):
    LOAD = "load"
    BUILD = "build"
    RESET = "reset"
    ACT = "act"


@dataclass(frozen=True)
class Failure:
    """Why a call failed in the child: what happened, its one-line detail and, when the agent's own code failed, its traceback."""

    summary: str  # "raised ZeroDivisionError", "called sys.exit(3)", or a langbench message
    detail: str = ""
    traceback: str = ""
    ours: bool = False  # a langbench check failed (not a class, cannot build): no traceback to show


@dataclass(frozen=True)
class Shown:
    """A returned value that did not cross the pipe as an integer, kept as its repr for the error message."""

    text: str

    def __repr__(self) -> str:
        return self.text


class BadReply(Exception):
    """An answer that is not one the protocol allows."""


def read_reply(call: Call, reply: Any) -> Any:
    """What an answer means, checked field by field: the value for OK, a Failure, or BadReply."""
    if not isinstance(reply, dict) or len(reply) != 1:
        raise BadReply("an answer is an object of one key")
    (key, value), = reply.items()
    if key == "failed":
        fields = {"summary": str, "detail": str, "traceback": str, "ours": bool}
        if not isinstance(value, dict) or set(value) != set(fields) or any(type(value[k]) is not t for k, t in fields.items()):
            raise BadReply("a failure is {summary, detail, traceback, ours}")
        return Failure(**value)
    if call is Call.ACT and key == "shown" and isinstance(value, str):
        return Shown(value[:200])
    if key != "ok":
        raise BadReply(f"an answer of kind {key[:40]!r}")
    if call is Call.LOAD and isinstance(value, dict) and set(value) == {"privileged"} and type(value["privileged"]) is bool:
        return value["privileged"]
    if call in (Call.BUILD, Call.RESET) and value is None:
        return None
    if call is Call.ACT and type(value) is int:
        return value
    raise BadReply(f"{str(value)[:60]!r} is not an answer to {call.value}")


def import_from_cwd(module_name: str) -> Any:
    """Import as `python -m` would: the current directory stays on the path, so the agent's own lazy imports work too."""
    cwd = os.getcwd()
    if cwd not in sys.path and "" not in sys.path:
        sys.path.insert(0, cwd)
    return importlib.import_module(module_name)


def check_agent_class(spec: str, factory: Any) -> type:
    """`factory` if it is a class with reset() and act(), else a one-line LangbenchError saying what it is."""
    missing = [method for method in ("reset", "act") if not callable(getattr(factory, method, None))]
    if not inspect.isclass(factory) or missing:
        what = f"a class without {' and '.join(m + '()' for m in missing)}" if inspect.isclass(factory) else f"not a class ({type(factory).__name__})"
        raise LangbenchError(f"agent {spec!r} is {what}: an agent is a class Agent(action_names, rng) with reset(observation, info) and act(observation) -> int")
    return factory


def load_agent_class(spec: str) -> type:
    """The class "module:Class" names, imported as `python -m` would; a one-line LangbenchError if it is not an agent class."""
    module_name, _, class_name = spec.partition(":")
    try:
        factory = getattr(import_from_cwd(module_name), class_name)
    except (ImportError, AttributeError) as exc:
        raise LangbenchError(f"cannot load agent {spec!r}: {exc}") from None
    return check_agent_class(spec, factory)


def _stop(process: subprocess.Popen[bytes], descriptors: tuple[int, int], cgroup: PidsCgroup | None, previous: Any) -> None:
    """Close the pipes, kill the agent's process group and cgroup (sealed: its PID namespace goes with it), reap it."""
    for fd in descriptors:
        try:
            os.close(fd)
        except OSError:
            pass
    try:
        os.killpg(process.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    if cgroup is not None:
        cgroup.kill()
    process.wait()
    if cgroup is not None:
        cgroup.remove()
    if previous is not None and threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, previous)


def _terminated(signum: int, frame: Any) -> None:
    raise AgentError("the evaluator was sent SIGTERM while an agent ran (an unsealed agent may send it); stopped, the log resumes")


class AgentProcess:
    """The parent's side: one child per agent spec, calls answered in order, each within its time bound."""

    def __init__(self, spec: str, step_timeout: float | None = DEFAULT_STEP_TIMEOUT, containment: Containment = Containment()) -> None:
        self.spec = spec
        self.step_timeout = step_timeout
        self.containment = containment
        started = launch(spec, (*WORKER, "3", "4"), containment)
        self.sealed = started.sealed
        make_undumpable()
        to_child, from_parent = os.pipe()
        to_parent, from_child = os.pipe()
        self._send_fd, self._receive_fd = from_parent, to_parent

        limit = bounded(containment, started.sealed)
        cgroup = PidsCgroup.create(containment.processes)

        def wire() -> None:  # in the child: the worker reads fd 3 and writes fd 4, whatever numbers the pipes got here
            high = [fcntl.fcntl(fd, fcntl.F_DUPFD, 10) for fd in (to_child, from_child)]
            for target, fd in zip((3, 4), high):
                os.dup2(fd, target)
            if cgroup is not None:
                cgroup.join()
            limit()

        try:
            self._process = subprocess.Popen(started.argv, cwd=started.cwd, env=started.env, stdin=subprocess.DEVNULL,
                                             pass_fds=(3, 4), preexec_fn=wire, start_new_session=True)
        except (OSError, subprocess.SubprocessError) as exc:
            if cgroup is not None:
                cgroup.remove()
            raise LangbenchError(f"cannot start the process of agent {spec!r} ({getattr(exc, 'strerror', None) or exc})") from None
        finally:
            os.close(to_child)
            os.close(from_child)
        previous = None
        if threading.current_thread() is threading.main_thread():
            previous = signal.signal(signal.SIGTERM, _terminated)
        self._finalizer = weakref.finalize(self, _stop, self._process, (self._send_fd, self._receive_fd), cgroup, previous)
        self.privileged: bool = self.call(Call.LOAD, {"spec": spec}, "loading")

    def call(self, call: Call, arguments: dict[str, Any], where: str) -> Any:
        """Send one call and wait for its answer; an AgentError naming the agent and `where` if it fails."""
        if self._process.poll() is not None:
            raise AgentError(f"agent {self.spec!r}: its process has ended ({where})")
        timeout = self.step_timeout if call in (Call.RESET, Call.ACT) else max(self.step_timeout or 0.0, LOAD_TIMEOUT)
        try:
            wire.send(self._send_fd, {"call": call.value, **arguments})
            payload = read_reply(call, wire.receive(self._receive_fd, wire.MAX_REPLY, timeout))
        except (EOFError, OSError):
            code = self._died()
            self.close()
            raise AgentError(f"agent {self.spec!r}: its process ended {where} (exit code {code})") from None
        except wire.FrameTimeout:
            self.close()
            raise AgentError(f"agent {self.spec!r} did not answer within {timeout:g} s {where} (--step-timeout)") from None
        except (wire.FrameError, BadReply) as exc:
            self.close()
            raise AgentError(f"agent {self.spec!r} broke the protocol {where}: {exc}") from None
        if isinstance(payload, Failure):
            self.close()
            if payload.ours:
                raise LangbenchError(payload.summary.replace("cannot build agent as", f"cannot build agent {self.spec!r} as"))
            detail = f": {payload.detail}" if payload.detail else ""
            hint = f" (--agent-memory {self.containment.memory / 2**30:g} GiB)" if payload.summary == "raised MemoryError" else ""
            raise AgentError(f"agent {self.spec!r} {payload.summary} {where}{detail}{hint}", payload.traceback)
        return payload

    def _died(self) -> str:
        """The child's exit code once it has ended (a signal as its name), waiting a moment for it."""
        try:
            code = self._process.wait(timeout=2)
        except subprocess.TimeoutExpired:
            return "none yet"
        if code < 0:
            name = signal.Signals(-code).name if -code in signal.valid_signals() else "a signal"
            return f"{code}, {name}" + (f"; --agent-memory is {self.containment.memory / 2**30:g} GiB" if name in ("SIGKILL", "SIGSEGV", "SIGABRT") else "")
        return str(code)

    def close(self) -> None:
        self._finalizer()


class SandboxedAgent:
    """An Agent whose reset() and act() run in the agent's process; evaluate's loop calls it like any other."""

    def __init__(self, process: AgentProcess, action_names: Sequence[str], rng: np.random.Generator) -> None:
        self.process = process
        self.episode_id = ""
        self.steps = 0
        process.call(Call.BUILD, {"action_names": list(action_names), "rng": json.dumps(rng.bit_generator.state)},
                     "building it as Agent(action_names, rng)")

    def reset(self, observation: dict[str, Any], info: dict[str, Any]) -> None:
        self.episode_id, self.steps = str(info.get("episode_id", "")), 0
        self.process.call(Call.RESET, {"observation": wire.pack_observation(observation), "info": info},
                          f"in reset() of episode {self.episode_id}")

    def act(self, observation: dict[str, Any]) -> Any:
        self.steps += 1
        return self.process.call(Call.ACT, {"observation": wire.pack_observation(observation)},
                                 f"in act() at step {self.steps} of episode {self.episode_id}")


class SandboxedFactory:
    """An AgentFactory for a `module:Class` agent: one child process, a fresh agent in it per split."""

    def __init__(self, process: AgentProcess) -> None:
        self.process = process
        self.privileged = process.privileged  # the agent's own declaration that it reads the solution
        self.sealed = process.sealed

    def __call__(self, action_names: Sequence[str], rng: np.random.Generator) -> SandboxedAgent:
        return SandboxedAgent(self.process, action_names, rng)

    def close(self) -> None:
        self.process.close()
