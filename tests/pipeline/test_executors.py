"""The same shard function on other executors: a real kill -9 and resume, and Ray tasks."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from langbench.pipeline.executors import ExecutorKind
from langbench.pipeline.generate import GenerateSettings, generate_split
from langbench.episodes.splits import load_splits

TRAIN = load_splits()["train"]


def shard_bytes(directory: Path) -> dict[str, bytes]:
    return {path.name: path.read_bytes() for path in sorted(directory.glob("*.jsonl.gz"))}


def test_ray_tasks_write_the_same_shards_as_local_processes(small_train: Path, tmp_path: Path) -> None:
    directory = tmp_path / "ray"
    generate_split(GenerateSettings(TRAIN, episodes=12, seed=7, workers=2, shard_size=4, executor=ExecutorKind.RAY), directory)
    assert shard_bytes(directory) == shard_bytes(small_train)


def test_kill_9_then_rerun_finishes_with_identical_shards(small_train: Path, tmp_path: Path) -> None:
    out = tmp_path / "killed"
    command = [sys.executable, "-m", "langbench", "generate", "--num-episodes", "12", "--shard-size", "4",
               "--seed", "7", "--workers", "1", "--out", str(out)]
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while not list((out / "train").glob(".*.done.json")) and time.monotonic() < deadline:
        time.sleep(0.05)
    os.kill(process.pid, signal.SIGKILL)
    process.wait()
    assert not (out / "train" / "manifest.json").exists()
    rerun = subprocess.run(command, capture_output=True, text=True, check=False)
    assert rerun.returncode == 0, rerun.stderr
    assert shard_bytes(out / "train") == shard_bytes(small_train)


def test_shards_do_not_depend_on_python_hash_randomisation(tmp_path: Path) -> None:
    """The release seeded episodes with hash(); ours must give the same bytes under any PYTHONHASHSEED."""
    outputs = []
    for hash_seed in ("1", "2"):
        out = tmp_path / hash_seed
        command = [sys.executable, "-m", "langbench", "generate", "--split", "referring_expressions", "--num-episodes", "3",
                   "--seed", "5", "--workers", "1", "--out", str(out)]
        subprocess.run(command, check=True, capture_output=True, env={**os.environ, "PYTHONHASHSEED": hash_seed})
        outputs.append(shard_bytes(out / "referring_expressions"))
    assert outputs[0] == outputs[1] and outputs[0]


def _children(pid: int) -> set[int]:
    """Live child processes of `pid`, from /proc."""
    found = set()
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid and fields[0] != "Z":
                found.add(int(entry.name))
    return found


def _alive(pid: int) -> bool:
    """Running (not gone, not a zombie waiting to be reaped)."""
    try:
        return (Path("/proc") / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads processes from /proc")
def test_workers_exit_by_themselves_after_kill_9_of_their_parent(tmp_path: Path) -> None:
    command = [sys.executable, "-m", "langbench", "generate", "--num-episodes", "4000", "--shard-size", "100",
               "--seed", "7", "--workers", "2", "--out", str(tmp_path / "out")]
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    workers: set[int] = set()
    while len(workers) < 2 and time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.1)
        workers = _children(process.pid)
    assert len(workers) == 2, "generate --workers 2 never started two workers"
    os.kill(process.pid, signal.SIGKILL)
    process.wait()
    deadline = time.monotonic() + 10
    while any(_alive(pid) for pid in workers) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not any(_alive(pid) for pid in workers)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="forks and reads processes from /proc")
def test_the_watchdog_alone_ends_a_worker_whose_parent_died(tmp_path: Path) -> None:
    """Without prctl (other systems), the parent-watching thread ends an orphaned worker by itself."""
    script = (
        "import os, threading, time\n"
        "from langbench.pipeline.executors import _watch_parent\n"
        "driver = os.getpid()\n"
        "ready_read, ready_write = os.pipe()\n"
        "child = os.fork()\n"
        "if child == 0:\n"
        "    null = os.open(os.devnull, os.O_WRONLY)\n"
        "    os.dup2(null, 1)\n"  # let go of the test's stdout pipe
        "    os.dup2(null, 2)\n"
        "    threading.Thread(target=_watch_parent, args=(driver, os.getppid()), daemon=True).start()\n"
        "    os.write(ready_write, b'x')\n"
        "    time.sleep(60)\n"
        "    os._exit(0)\n"
        "os.read(ready_read, 1)\n"  # the orphan-to-be is watching: now the driver dies
        "print(child, flush=True)\n"
        "os._exit(0)\n"
    )
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True, timeout=60)
    child = int(result.stdout.strip())
    deadline = time.monotonic() + 10
    while _alive(child) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not _alive(child)
