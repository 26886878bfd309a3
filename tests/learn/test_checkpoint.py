"""Checkpoints hold data only: a run's state round-trips through safetensors and JSON, and a pickle is never read."""

from __future__ import annotations

import pickle
import shutil
from pathlib import Path

import pytest
import torch
from click.testing import CliRunner, Result

from langbench.cli import cli
from langbench.errors import LangbenchError
from langbench.learn import checkpoint
from tests.one_line import assert_one_line_error


def run(*args: object) -> Result:
    return CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)


class WritesAFile:
    """Unpickling this calls open(...).write(...): what a hostile checkpoint.pt would do with os.system."""

    def __init__(self, target: Path) -> None:
        self.target = target

    def __reduce__(self) -> tuple[object, ...]:
        return (eval, (f"open({str(self.target)!r}, 'w').write('ran')",))


def test_a_policy_and_its_optimizer_round_trip_exactly(tmp_path: Path) -> None:
    layer = torch.nn.Linear(3, 2)
    optimizer = torch.optim.Adam(layer.parameters(), lr=1e-3)
    layer(torch.randn(4, 3)).sum().backward()
    optimizer.step()
    state = {"algo": "bc", "policy": layer.state_dict(), "optimizer": optimizer.state_dict(), "done": 3, "note": None}
    checkpoint.write(tmp_path / "c.safetensors", state)
    back = checkpoint.read(tmp_path / "c.safetensors")
    assert back["algo"] == "bc" and back["done"] == 3 and back["note"] is None
    assert all(torch.equal(back["policy"][key], value) for key, value in layer.state_dict().items())
    assert back["optimizer"]["param_groups"] == optimizer.state_dict()["param_groups"]  # integer keys and tuples come back as such
    assert set(back["optimizer"]["state"]) == {0, 1}
    assert torch.equal(back["optimizer"]["state"][0]["exp_avg"], optimizer.state_dict()["state"][0]["exp_avg"])
    torch.optim.Adam(layer.parameters(), lr=1e-3).load_state_dict(back["optimizer"])
    assert checkpoint.encode(state) == checkpoint.encode(back)  # the same state gives the same bytes


def test_a_value_that_is_not_data_is_refused_when_written(tmp_path: Path) -> None:
    with pytest.raises(TypeError, match="object at policy"):
        checkpoint.write(tmp_path / "c.safetensors", {"policy": object()})
    assert not (tmp_path / "c.safetensors").exists()


@pytest.mark.parametrize("content", [b"", b"not a checkpoint at all", b"\x08\x00\x00\x00\x00\x00\x00\x00{}      "])
def test_a_file_that_is_not_a_checkpoint_is_one_error(tmp_path: Path, content: bytes) -> None:
    (tmp_path / "c.safetensors").write_bytes(content)
    with pytest.raises(LangbenchError, match="c.safetensors: not a"):
        checkpoint.read(tmp_path / "c.safetensors")


def test_a_skeleton_naming_a_missing_tensor_is_refused(tmp_path: Path) -> None:
    from safetensors.torch import save

    (tmp_path / "c.safetensors").write_bytes(save({"a": torch.zeros(1)}, metadata={checkpoint.SKELETON: '{"policy": {"$tensor": "b"}}'}))
    with pytest.raises(LangbenchError, match="names no tensor"):
        checkpoint.read(tmp_path / "c.safetensors")


def test_a_malicious_pickle_checkpoint_runs_nothing(learn_root: Path, bc_run: Path, tmp_path: Path) -> None:
    target = tmp_path / "pwned"
    payload = pickle.dumps({"policy": WritesAFile(target)})
    pickle.loads(payload)
    assert target.exists()  # the payload works: loading it as a pickle writes the file
    target.unlink()
    pickled = tmp_path / "pickled"
    shutil.copytree(bc_run, pickled)
    (pickled / "checkpoint.safetensors").unlink()
    (pickled / "checkpoint.pt").write_bytes(payload)
    disguised = tmp_path / "disguised"
    shutil.copytree(bc_run, disguised)
    (disguised / "checkpoint.safetensors").write_bytes(payload)
    for run_dir, needle in ((pickled, "checkpoint.pt is a pickle"), (disguised, "not a safetensors file")):
        assert_one_line_error(run("evaluate", "--agent", "learned", "--checkpoint", run_dir, "--data", learn_root, "--max-episodes", 1), needle)
        assert_one_line_error(run("train", "--algo", "bc", "--data", learn_root, "--out", tmp_path / f"from_{run_dir.name}",
                                  "--init", run_dir, "--epochs", 1), needle)  # bc: the episode policy bc_run holds is its to start from
        assert not target.exists()


def test_a_checkpoint_whose_fields_are_not_trains_is_one_line(learn_root: Path, bc_run: Path, tmp_path: Path) -> None:
    for name, state in (("no_policy", {"algo": "bc", "policy": 3, "optimizer": None, "done": 1}),
                        ("negative_done", {"algo": "bc", "policy": {}, "optimizer": None, "done": -4})):
        copy = tmp_path / name
        shutil.copytree(bc_run, copy)
        checkpoint.write(copy / "checkpoint.safetensors", state)
        assert_one_line_error(run("evaluate", "--agent", "learned", "--checkpoint", copy, "--data", learn_root, "--max-episodes", 1),
                              "checkpoint.safetensors: the checkpoint")
