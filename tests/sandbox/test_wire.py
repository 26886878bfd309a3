"""The sandbox's wire carries data only: frames are bounded JSON, and an answer is believed only in the shapes the protocol allows."""

from __future__ import annotations

import os
import pickle

import numpy as np
import pytest

from langbench.sandbox import wire
from langbench.sandbox.process import BadReply, Call, Failure, Shown, read_reply


@pytest.fixture()
def pipe() -> tuple[int, int]:
    read, write = os.pipe()
    yield read, write
    for fd in (read, write):
        try:
            os.close(fd)
        except OSError:
            pass


def test_a_frame_round_trips_and_an_observation_keeps_its_array_types(pipe: tuple[int, int]) -> None:
    read, write = pipe
    observation = {"instruction": "put the apple away", "location": 3, "visible": np.array([0, 2, 1], np.uint8)}
    wire.send(write, {"call": "act", "observation": wire.pack_observation(observation)})
    back = wire.unpack_observation(wire.receive(read, wire.MAX_REQUEST, 1.0)["observation"])
    assert back["instruction"] == observation["instruction"] and back["location"] == 3
    assert back["visible"].dtype == np.uint8 and back["visible"].tolist() == [0, 2, 1]


@pytest.mark.parametrize("raw, says", [
    (pickle.dumps(object()), "over the"),  # a pickle's first bytes read as a length far over the bound
    ((5).to_bytes(4, "big") + b"{nope", "not JSON"),
])
def test_a_frame_that_is_not_one_is_refused(pipe: tuple[int, int], raw: bytes, says: str) -> None:
    read, write = pipe
    os.write(write, raw)
    with pytest.raises(wire.FrameError, match=says):
        wire.receive(read, wire.MAX_REPLY, 1.0)


def test_a_frame_cut_short_a_closed_pipe_and_silence(pipe: tuple[int, int]) -> None:
    read, write = pipe
    with pytest.raises(wire.FrameTimeout):
        wire.receive(read, wire.MAX_REPLY, 0.05)
    os.write(write, (10).to_bytes(4, "big") + b"{}")
    os.close(write)
    with pytest.raises(wire.FrameError, match="closed"):
        wire.receive(read, wire.MAX_REPLY, 1.0)
    with pytest.raises(EOFError):
        wire.receive(read, wire.MAX_REPLY, 1.0)


def test_only_the_protocols_answers_are_believed() -> None:
    assert read_reply(Call.ACT, {"ok": 3}) == 3
    assert repr(read_reply(Call.ACT, {"shown": "'nav(sink)'"})) == "'nav(sink)'" and isinstance(read_reply(Call.ACT, {"shown": "x"}), Shown)
    assert read_reply(Call.LOAD, {"ok": {"privileged": False}}) is False
    assert read_reply(Call.RESET, {"failed": {"summary": "raised X", "detail": "", "traceback": "", "ours": False}}) == Failure("raised X")
    for call, reply in ((Call.ACT, {"ok": True}), (Call.ACT, {"ok": 1.5}), (Call.ACT, {"ok": 1, "extra": 2}), (Call.RESET, {"ok": 1}),
                        (Call.LOAD, {"ok": {"privileged": 1}}), (Call.LOAD, {"shown": "True"}), (Call.ACT, [3]),
                        (Call.RESET, {"failed": {"summary": "x"}}), (Call.ACT, {"ok": {"__class__": "os.system"}})):
        with pytest.raises(BadReply):
            read_reply(call, reply)
