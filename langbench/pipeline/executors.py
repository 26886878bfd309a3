"""Run shard jobs: inline, in local processes, or as Ray tasks; the shard function is the same everywhere."""

from __future__ import annotations

import ctypes
import enum
import os
import signal
import socket
import sys
import threading
import time
from collections.abc import Callable, Generator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from typing import TypeVar

from langbench.errors import LangbenchError, install_hint
from langbench.files import process_alive

Job = TypeVar("Job")
Result = TypeVar("Result")
CONNECT_TIMEOUT = 5.0  # seconds to reach a Ray cluster's address before giving up


class ExecutorKind(str, enum.Enum):
    LOCAL = "local"
    RAY = "ray"


PARENT_POLL_SECONDS = 0.5  # how often a worker checks that the process that started it is still there
PR_SET_PDEATHSIG = 1  # prctl option (linux/prctl.h): a signal the kernel sends when the parent dies


def _watch_parent(pid: int, parent: int) -> None:
    """Exit this process once the driver `pid` is gone, or once it is handed from `parent` to another one."""
    while process_alive(pid) and os.getppid() == parent:
        time.sleep(PARENT_POLL_SECONDS)
    os._exit(1)  # the driver is gone (killed, even with -9): nothing will read this worker's result


def die_with_parent(pid: int) -> None:
    """Worker initialiser: exit as soon as the driver process `pid` is gone.

    On Linux the kernel sends SIGKILL when the parent dies (prctl PR_SET_PDEATHSIG); everywhere a
    daemon thread also polls the parent and exits when it has gone, which covers other systems and a
    parent that died before prctl was set.
    """
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):
            pass  # no prctl in this libc: the watchdog thread alone will do
    parent = os.getppid()  # the driver when forked, a fork server under other start methods
    threading.Thread(target=_watch_parent, args=(pid, parent), name="langbench-parent-watch", daemon=True).start()


def run_local(function: Callable[[Job], Result], jobs: Sequence[Job], workers: int) -> Generator[tuple[Job, Result], None, None]:
    """Jobs in worker processes (inline for one worker), yielded as they finish."""
    if workers <= 1 or len(jobs) <= 1:
        for job in jobs:
            yield job, function(job)
        return
    with ProcessPoolExecutor(max_workers=min(workers, len(jobs)), initializer=die_with_parent, initargs=(os.getpid(),)) as pool:
        futures = {pool.submit(function, job): job for job in jobs}
        try:
            for future in as_completed(futures):
                try:
                    result = future.result()
                except BrokenProcessPool:
                    raise LangbenchError("a worker process died (killed by a signal: the out-of-memory killer, kill -9?); "
                                         "the finished shards are kept, rerun the same command to resume") from None
                yield futures[future], result
        finally:  # the caller failed (say, a full disk) or stopped early: start no further job
            for future in futures:
                future.cancel()


def check_reachable(address: str, timeout: float = CONNECT_TIMEOUT) -> None:
    """Fail in seconds when nothing listens at a Ray cluster's host:port (ray.init would retry for minutes)."""
    if address == "auto":
        return
    host, _, port = address.removeprefix("ray://").rpartition(":")
    if not host or not port.isdigit():
        raise LangbenchError(f"--ray-address: expected HOST:PORT, ray://HOST:PORT or auto, got {address!r}")
    try:
        with socket.create_connection((host, int(port)), timeout=timeout):
            pass
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise LangbenchError(f"--ray-address: no Ray cluster answers at {address} ({reason})") from None


def run_ray(
    function: Callable[[Job], Result], jobs: Sequence[Job], workers: int, address: str | None
) -> Generator[tuple[Job, Result], None, None]:
    """Jobs as Ray tasks on a cluster at `address`, or on a local Ray instance with `workers` CPUs."""
    try:
        import ray
    except ImportError:
        raise LangbenchError(f"--executor ray needs Ray: {install_hint('ray')}") from None
    started_here = not ray.is_initialized()  # generate_split has already probed `address` (check_reachable)
    if started_here:
        options = {"address": address} if address else {"num_cpus": workers}
        ray.init(**options, include_dashboard=False, log_to_driver=False, logging_level="ERROR")
    try:
        task = ray.remote(function)
        pending = {task.remote(job): job for job in jobs}
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            for reference in done:
                yield pending.pop(reference), ray.get(reference)
    finally:
        if started_here:
            ray.shutdown()


def run_jobs(
    function: Callable[[Job], Result],
    jobs: Sequence[Job],
    kind: ExecutorKind = ExecutorKind.LOCAL,
    workers: int = 1,
    address: str | None = None,
) -> Generator[tuple[Job, Result], None, None]:
    if kind is ExecutorKind.RAY:
        return run_ray(function, jobs, workers, address)
    return run_local(function, jobs, workers)
