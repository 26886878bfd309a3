"""A user's agent in its own process: it sees its observation and info, never the evaluator's memory.

An agent given as `module:Class` could otherwise walk `gc.get_objects()` or the caller's stack
frames to the Episode and replay its plan. Here the class is imported and run in a child started
with the `spawn` method (a fresh interpreter, not a fork of ours, so nothing of the evaluator's
memory is in it). The protocol is one message per call over a pipe:

    parent -> child                          child -> parent
    (LOAD, spec)                             (OK, privileged: bool)
    (BUILD, action_names, rng)               (OK, None)
    (RESET, observation, info)               (OK, None)
    (ACT, observation)                       (OK, returned value)
    any                                      (FAILED, Failure)   the call raised or exited

The same boundary bounds every call in time (`step_timeout`), turns `sys.exit` inside the agent
into an agent error, keeps the agent's `print` off our stdout (the child's stdout is its stderr),
and leaves the evaluator's observation and info untouched whatever the agent does to its copies.
"""

from __future__ import annotations

import enum
import importlib
import inspect
import multiprocessing
import numbers
import os
import signal
import sys
import traceback
import weakref
from collections.abc import Sequence
from dataclasses import dataclass
from multiprocessing.connection import Connection
from typing import Any

import numpy as np

from langbench.errors import AgentError, LangbenchError

DEFAULT_STEP_TIMEOUT = 60.0  # seconds one reset() or act() may take
LOAD_TIMEOUT = 120.0  # seconds importing and building the agent may take (a model may load then), at least


class Call(enum.Enum):
    LOAD = "load"
    BUILD = "build"
    RESET = "reset"
    ACT = "act"


class Reply(enum.Enum):
    OK = "ok"
    FAILED = "failed"


@dataclass(frozen=True)
class Failure:
    """Why a call failed in the child: what happened, its one-line detail and, when the agent's own code failed, its traceback."""

    summary: str  # "raised ZeroDivisionError", "called sys.exit(3)", or a langbench message
    detail: str = ""
    traceback: str = ""
    ours: bool = False  # a langbench check failed (not a class, cannot build): no traceback to show


@dataclass(frozen=True)
class Shown:
    """A returned value that does not cross the pipe as itself, kept as its repr for the error message."""

    text: str

    def __repr__(self) -> str:
        return self.text


def _portable(value: Any) -> Any:
    """What act() returned, as a value the parent can check without running any of the agent's code."""
    if type(value) in (int, float, str, bool, type(None)):
        return value
    if isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_)):
        return int(value)
    return Shown(repr(value)[:200])


def _agent_traceback(exc: BaseException) -> str:
    """The traceback from the agent's frames on: the child loop's own frame is left out."""
    return "".join(traceback.format_exception(type(exc), exc, exc.__traceback__.tb_next if exc.__traceback__ else None))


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


def _serve(connection: Connection) -> None:
    """The child's loop: answer each call until the parent hangs up."""
    agent: Any = None
    factory: Any = None
    while True:
        try:
            message = connection.recv()
        except (EOFError, OSError):
            return
        call, arguments = message[0], message[1:]
        try:
            if call is Call.LOAD:
                factory = load_agent_class(*arguments)
                result: Any = getattr(factory, "privileged", False) is True
            elif call is Call.BUILD:
                try:
                    agent = factory(*arguments)
                except TypeError as exc:
                    raise LangbenchError(f"cannot build agent as Agent(action_names, rng): {exc}") from None
                result = None
            elif call is Call.RESET:
                agent.reset(*arguments)
                result = None
            else:
                result = _portable(agent.act(*arguments))
        except LangbenchError as exc:
            connection.send((Reply.FAILED, Failure(str(exc), ours=True)))
            continue
        except SystemExit as exc:
            connection.send((Reply.FAILED, Failure(f"called sys.exit({exc.code!r})", traceback=_agent_traceback(exc))))
            continue
        except BaseException as exc:  # the agent's own error, whatever it is, is reported, never our crash
            detail = (str(exc).splitlines() or [""])[0][:300]
            connection.send((Reply.FAILED, Failure(f"raised {type(exc).__name__}", detail, _agent_traceback(exc))))
            continue
        connection.send((Reply.OK, result))


def child_main(connection: Connection) -> None:
    """Entry point of the agent's process: its prints go to stderr, Ctrl-C is the parent's to handle."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    os.dup2(2, 1)
    sys.stdout = sys.stderr
    sys.argv = ["langbench-agent"]  # the evaluator's command line (its --data) is not the agent's to read
    _serve(connection)


def _stop(process: Any, connection: Connection) -> None:
    connection.close()
    process.join(timeout=2)
    if process.is_alive():
        process.kill()
        process.join()


class AgentProcess:
    """The parent's side: one child per agent spec, calls answered in order, each within its time bound."""

    def __init__(self, spec: str, step_timeout: float | None = DEFAULT_STEP_TIMEOUT) -> None:
        self.spec = spec
        self.step_timeout = step_timeout
        context = multiprocessing.get_context("spawn")
        self._connection, child = context.Pipe()
        self._process = context.Process(target=child_main, args=(child,), daemon=True, name=f"agent {spec}")
        self._process.start()
        child.close()
        self._finalizer = weakref.finalize(self, _stop, self._process, self._connection)
        self.privileged: bool = self.call(Call.LOAD, (spec,), "loading")

    def call(self, call: Call, arguments: tuple[Any, ...], where: str) -> Any:
        """Send one call and wait for its answer; an AgentError naming the agent and `where` if it fails."""
        if not self._process.is_alive():
            raise AgentError(f"agent {self.spec!r}: its process has ended ({where})")
        timeout = self.step_timeout if call in (Call.RESET, Call.ACT) else max(self.step_timeout or 0.0, LOAD_TIMEOUT)
        try:
            self._connection.send((call, *arguments))
            answered = self._connection.poll(timeout)
            reply, payload = self._connection.recv() if answered else (None, None)
        except (EOFError, OSError, BrokenPipeError):
            self._process.join(timeout=2)
            self.close()
            raise AgentError(f"agent {self.spec!r}: its process ended {where} (exit code {self._process.exitcode})") from None
        if reply is None:
            self._process.kill()  # it is still busy in the agent's code: no point waiting for it
            self.close()
            raise AgentError(f"agent {self.spec!r} did not answer within {timeout:g} s {where} (--step-timeout)")
        if reply is Reply.FAILED:
            if payload.ours:
                self.close()
                raise LangbenchError(payload.summary.replace("cannot build agent as", f"cannot build agent {self.spec!r} as"))
            self.close()
            detail = f": {payload.detail}" if payload.detail else ""
            raise AgentError(f"agent {self.spec!r} {payload.summary} {where}{detail}", payload.traceback)
        return payload

    def close(self) -> None:
        self._finalizer()


class SandboxedAgent:
    """An Agent whose reset() and act() run in the agent's process; evaluate's loop calls it like any other."""

    def __init__(self, process: AgentProcess, action_names: Sequence[str], rng: np.random.Generator) -> None:
        self.process = process
        self.episode_id = ""
        self.steps = 0
        process.call(Call.BUILD, (tuple(action_names), rng), "building it as Agent(action_names, rng)")

    def reset(self, observation: dict[str, Any], info: dict[str, Any]) -> None:
        self.episode_id, self.steps = str(info.get("episode_id", "")), 0
        self.process.call(Call.RESET, (observation, info), f"in reset() of episode {self.episode_id}")

    def act(self, observation: dict[str, Any]) -> Any:
        self.steps += 1
        return self.process.call(Call.ACT, (observation,), f"in act() at step {self.steps} of episode {self.episode_id}")


class SandboxedFactory:
    """An AgentFactory for a `module:Class` agent: one child process, a fresh agent in it per split."""

    privileged = False

    def __init__(self, process: AgentProcess) -> None:
        self.process = process

    def __call__(self, action_names: Sequence[str], rng: np.random.Generator) -> SandboxedAgent:
        return SandboxedAgent(self.process, action_names, rng)

    def close(self) -> None:
        self.process.close()
