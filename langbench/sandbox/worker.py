"""The agent's process: `python -m langbench.sandbox.worker READ_FD WRITE_FD` imports the agent and answers calls.

It is started by sandbox/process.py (sealed by sandbox/seal.py where the kernel allows). Each request is one
JSON frame (sandbox/wire.py) naming a call; each answer is one frame, `{"ok": value}`,
`{"shown": repr}` for a returned value that is not an integer, or `{"failed": {...}}`:

    {"call": "load", "spec": "module:Class"}                   {"ok": {"privileged": bool}}
    {"call": "build", "action_names": [...], "rng": state}     {"ok": null}
    {"call": "reset", "observation": ..., "info": {...}}       {"ok": null}
    {"call": "act", "observation": ...}                        {"ok": int} or {"shown": "'nav'"}

The agent's prints go to stderr (stdout is the evaluator's), Ctrl-C is the evaluator's to handle,
and `sys.exit` or any exception inside the agent becomes a failure answer, never a silent death.
"""

from __future__ import annotations

import json
import numbers
import os
import signal
import sys
import traceback
from typing import Any

import numpy as np

from langbench.sandbox.wire import MAX_REQUEST, FrameError, receive, send, unpack_observation
from langbench.sandbox.process import load_agent_class
from langbench.errors import LangbenchError

TRACEBACK_LIMIT = 1 << 16  # characters of the agent's traceback sent back (the frame has a bound too)


def _generator(state: str) -> np.random.Generator:
    """The evaluator's generator for this split, rebuilt from its bit generator's state."""
    data = json.loads(state)
    bit_generator = getattr(np.random, data["bit_generator"])()
    bit_generator.state = data
    return np.random.Generator(bit_generator)


def _answer(value: Any) -> dict[str, Any]:
    """What act() returned: an integer as itself, anything else as its repr for the evaluator's error message."""
    if isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_)) and -2**63 <= int(value) < 2**63:
        return {"ok": int(value)}
    return {"shown": repr(value)[:200]}


def _agent_traceback(exc: BaseException) -> str:
    """The traceback from the agent's frames on: this loop's own frame is left out."""
    text = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__.tb_next if exc.__traceback__ else None))
    return text[-TRACEBACK_LIMIT:]


def _failure(summary: str, detail: str = "", trace: str = "", ours: bool = False) -> dict[str, Any]:
    return {"failed": {"summary": summary[:500], "detail": detail[:300], "traceback": trace, "ours": ours}}


def serve(read_fd: int, write_fd: int) -> None:
    """Answer each call until the evaluator hangs up."""
    factory: Any = None
    agent: Any = None
    while True:
        try:
            request = receive(read_fd, MAX_REQUEST)
        except (EOFError, FrameError, OSError):
            return
        call = request["call"]
        try:
            if call == "load":
                factory = load_agent_class(request["spec"])
                reply: dict[str, Any] = {"ok": {"privileged": getattr(factory, "privileged", False) is True}}
            elif call == "build":
                try:
                    agent = factory(tuple(request["action_names"]), _generator(request["rng"]))
                except TypeError as exc:
                    raise LangbenchError(f"cannot build agent as Agent(action_names, rng): {exc}") from None
                reply = {"ok": None}
            elif call == "reset":
                info = request["info"]
                info["skills"] = tuple(info.get("skills", ()))
                agent.reset(unpack_observation(request["observation"]), info)
                reply = {"ok": None}
            else:
                reply = _answer(agent.act(unpack_observation(request["observation"])))
        except LangbenchError as exc:
            reply = _failure(str(exc), ours=True)
        except SystemExit as exc:
            reply = _failure(f"called sys.exit({exc.code!r})", trace=_agent_traceback(exc))
        except BaseException as exc:  # the agent's own error, whatever it is, is reported, never our crash
            reply = _failure(f"raised {type(exc).__name__}", (str(exc).splitlines() or [""])[0], _agent_traceback(exc))
        try:
            send(write_fd, reply)
        except OSError:
            return


def main() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    read_fd, write_fd = int(sys.argv[1]), int(sys.argv[2])
    os.dup2(2, 1)
    sys.stdout = sys.stderr
    sys.argv = ["langbench-agent"]
    serve(read_fd, write_fd)


if __name__ == "__main__":
    main()
