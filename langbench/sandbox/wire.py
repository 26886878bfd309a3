"""The sandbox's wire format: length-prefixed JSON frames over a pipe, data only, bounded in size and time.

An agent's process and the evaluator share nothing but two pipes. Each message is a 4-byte big-endian
length and that many bytes of JSON (orjson), so reading one can only ever build dicts, lists, strings
and numbers: no pickle, no object whose loading runs code. A frame longer than its reader's limit, a
header or body cut short, or bytes that are not JSON are a `FrameError`, and a reader that waits past
its deadline gets `FrameTimeout`; the evaluator turns either into one line about the agent.
"""

from __future__ import annotations

import os
import select
import time
from typing import Any

import numpy as np
import orjson

HEADER = 4
MAX_REQUEST = 1 << 22  # what the evaluator sends: an observation and info (about 1 KB; 4 MiB with room for images)
MAX_REPLY = 1 << 20  # what an agent may answer: an action, or a failure with its traceback


class FrameError(Exception):
    """A frame that is not one: cut short, too long, or not JSON."""


class FrameTimeout(Exception):
    """No whole frame arrived before the deadline."""


def encode(message: Any) -> bytes:
    """One frame: the length, then the JSON (numpy arrays and scalars as plain lists and numbers)."""
    body = orjson.dumps(message, option=orjson.OPT_SERIALIZE_NUMPY)
    return len(body).to_bytes(HEADER, "big") + body


def send(fd: int, message: Any) -> None:
    """Write one whole frame (BrokenPipeError when the reader is gone)."""
    view = memoryview(encode(message))
    while view:
        view = view[os.write(fd, view):]


def _read_exactly(fd: int, count: int, deadline: float | None) -> bytes:
    chunks, missing = [], count
    while missing:
        if deadline is not None:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([fd], [], [], left)[0]:
                raise FrameTimeout()
        chunk = os.read(fd, min(missing, 1 << 16))
        if not chunk:
            raise FrameError(f"the pipe closed {count - missing} bytes into a {count}-byte read")
        chunks.append(chunk)
        missing -= len(chunk)
    return b"".join(chunks)


def receive(fd: int, limit: int, timeout: float | None = None) -> Any:
    """The next frame's JSON value; FrameError for a bad frame, EOFError when the pipe closed between frames."""
    deadline = None if timeout is None else time.monotonic() + timeout
    try:
        header = _read_exactly(fd, HEADER, deadline)
    except FrameError:
        raise EOFError() from None
    length = int.from_bytes(header, "big")
    if length > limit:
        raise FrameError(f"a frame of {length:,} bytes, over the {limit:,} allowed")
    body = _read_exactly(fd, length, deadline)
    try:
        return orjson.loads(body)
    except orjson.JSONDecodeError as exc:
        raise FrameError(f"a frame that is not JSON ({exc})") from None


def pack_observation(observation: dict[str, Any]) -> dict[str, Any]:
    """An observation as a frame's value: arrays travel as lists with their dtype, so the agent sees the same types."""
    arrays = {key: value.dtype.str for key, value in observation.items() if isinstance(value, np.ndarray)}
    return {"values": observation, "arrays": arrays}


def unpack_observation(packed: dict[str, Any]) -> dict[str, Any]:
    """The observation `pack_observation` sent, its arrays rebuilt with their dtypes."""
    values = dict(packed["values"])
    for key, dtype in packed["arrays"].items():
        values[key] = np.asarray(values[key], dtype=np.dtype(dtype))
    return values
