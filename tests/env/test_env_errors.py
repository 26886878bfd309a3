"""The environment's errors keep their message through Gymnasium's async vector env, and its frame size is bounded (issue 33, item 14).

A worker's error is pickled to the main process, which re-raises `exctype(value)`: the error is rebuilt from
itself. Before, a LangbenchError's __str__ then returned the error object, and the message was lost in a TypeError.
"""

from __future__ import annotations

import functools
import pickle
from pathlib import Path

import gymnasium
import pytest

from langbench.env import LanguageRearrangementEnv
from langbench.env.env import MAX_IMAGE_SIZE, MIN_IMAGE_SIZE
from langbench.errors import AgentError, LangbenchError, ModelServerError, ShardError


@pytest.mark.parametrize("error", [LangbenchError("plain"), ShardError("sha256 differs", Path("train/train-00000.jsonl.gz")),
                                   AgentError("agent 'x' raised", "Traceback: its own"), ModelServerError("refused", "http://x/v1")])
def test_an_error_survives_the_pickle_and_rebuild_of_a_vector_env_worker(error: LangbenchError) -> None:
    value = pickle.loads(pickle.dumps(error))
    rebuilt = type(value)(value)  # what gymnasium's AsyncVectorEnv raises in the main process
    assert type(rebuilt) is type(error) and str(rebuilt) == str(error)
    assert (rebuilt.message, rebuilt.where) == (error.message, error.where)
    assert getattr(rebuilt, "agent_traceback", None) == getattr(error, "agent_traceback", None)


@pytest.mark.filterwarnings("ignore:.*(Received the following error|Raising the last exception|Traceback):UserWarning")
def test_an_error_inside_an_async_vector_env_keeps_its_message(env_split: Path) -> None:
    envs = gymnasium.vector.AsyncVectorEnv([functools.partial(LanguageRearrangementEnv, env_split)])
    try:
        with pytest.raises(LangbenchError, match=r"^episode_index 1000000 out of range: \d+ episodes$"):
            envs.reset(options={"episode_index": 10**6})
    finally:
        envs.close()


@pytest.mark.parametrize("size", [MIN_IMAGE_SIZE - 1, MAX_IMAGE_SIZE + 1, 100_000, True, 64.0])
def test_rgb_size_is_bounded_before_anything_is_allocated(env_split: Path, size: object) -> None:
    with pytest.raises(LangbenchError, match=f"rgb_size must be an integer from {MIN_IMAGE_SIZE} to {MAX_IMAGE_SIZE} pixels"):
        LanguageRearrangementEnv(env_split, rgb=True, rgb_size=size)  # type: ignore[arg-type]
