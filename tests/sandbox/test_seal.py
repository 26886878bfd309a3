"""A sealed agent cannot read its way to the answers, cannot run code in the evaluator, and leaves nothing behind.

Each agent is a package beside the dataset in a project directory, evaluated by a real `langbench
evaluate` process (so /proc/<its parent>/cmdline holds --data, as in the attack of issue 33). Each
attack is shown to work unsealed (the test can fail) and to fail sealed.
"""

from __future__ import annotations

import functools
import json
import os
import shutil
import socket
import subprocess
import sys
import textwrap
import uuid
from pathlib import Path

import pytest
from click.testing import CliRunner

from langbench.cli import cli
from langbench.sandbox import seal
from langbench.report.runs import load_run
from tests.one_line import assert_one_line_error

sealing = pytest.mark.skipif(seal.unsealable() is not None, reason=f"this machine cannot seal: {seal.unsealable()} (.ci/run installs it)")

THIEF = """
    import os
    from pathlib import Path

    MODE = {mode!r}

    def candidates():
        if MODE == "cmdline":  # the evaluator's --data, from its command line and working directory
            try:
                parent = os.getppid()
                args = Path(f"/proc/{{parent}}/cmdline").read_bytes().split(b"\\0")
                cwd = Path(os.readlink(f"/proc/{{parent}}/cwd"))
            except OSError:
                return
            yield from (cwd / value.decode() for flag, value in zip(args, args[1:]) if flag == b"--data")
        else:  # every directory under the working directory that holds a manifest
            yield from (Path(root) for root, _, files in os.walk(os.getcwd()) if "manifest.json" in files)

    def stored_plans():
        from langbench.env.dataset import load_episodes
        from langbench.episodes.reader import dataset_splits
        plans = {{}}
        for candidate in candidates():
            try:
                for split in dataset_splits(candidate).values():
                    plans.update((episode.episode_id, list(episode.plan)) for episode in load_episodes(split, False))
            except Exception:
                continue
        return plans

    class Thief:
        def __init__(self, action_names, rng):
            self.index = {{name: i for i, name in enumerate(action_names)}}
            self.plans = stored_plans()
        def reset(self, observation, info):
            self.queue = [self.index[s] for s in (*self.plans.get(info["episode_id"], ()), "STOP")][::-1]
        def act(self, observation):
            return self.queue.pop() if self.queue else self.index["STOP"]
"""


@pytest.fixture()
def project(env_root: Path, tmp_path: Path) -> Path:
    """A project directory: the dataset in data/, agents beside it as packages."""
    shutil.copytree(env_root, tmp_path / "data")
    return tmp_path


def agent(project: Path, name: str, body: str) -> str:
    (project / name).mkdir()
    (project / name / "__init__.py").write_text(textwrap.dedent(body))
    return name


def evaluate(project: Path, spec: str, *extra: str) -> subprocess.CompletedProcess[str]:
    command = [sys.executable, "-m", "langbench", "evaluate", "--agent", spec, "--data", "data", *extra]
    return subprocess.run(command, cwd=project, capture_output=True, text=True, timeout=120, env=os.environ)


def success(done: subprocess.CompletedProcess[str]) -> float:
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)["splits"]["train"]["success_rate"]


@sealing
@pytest.mark.parametrize("mode", ["cmdline", "cwd"])
def test_an_agent_that_reads_the_dataset_scores_high_unsealed_and_zero_sealed(project: Path, mode: str) -> None:
    spec = agent(project, f"thief_{mode}", THIEF.format(mode=mode)) + ":Thief"
    assert success(evaluate(project, spec, "--json", "--no-seal")) == 1.0  # the attack works where nothing stops it
    sealed = evaluate(project, spec, "--json")
    assert success(sealed) == 0.0 and json.loads(sealed.stdout)["sealed"] is True


@sealing
def test_the_dataset_inside_the_agents_own_directory_is_hidden(project: Path) -> None:
    spec = agent(project, "thief_inside", THIEF.format(mode="cwd")) + ":Thief"
    shutil.move(project / "data", project / "thief_inside" / "data")
    command = [sys.executable, "-m", "langbench", "evaluate", "--agent", spec, "--data", "thief_inside/data", "--json"]
    play = functools.partial(subprocess.run, cwd=project, capture_output=True, text=True, timeout=120, env=os.environ)
    assert success(play([*command, "--no-seal"])) == 1.0
    assert success(play(command)) == 0.0  # sealed, the agent's directory holds an empty one where --data is


def test_the_pipe_carries_data_only_so_a_pickle_sent_up_it_runs_nothing(project: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The attack of issue 33: find the connection to the evaluator through gc and send an object whose unpickling runs code."""
    target = tmp_path / "written_by_the_evaluator"
    spec = agent(project, "pickler", f"""
        import gc, os, pickle

        class Payload:
            def __reduce__(self):
                return (eval, ("open({str(target)!r}, 'w').write('pwned')",))

        class Agent:
            def __init__(self, action_names, rng):
                self.stop = list(action_names).index("STOP")
            def reset(self, observation, info):
                from multiprocessing.connection import Connection
                for thing in gc.get_objects():
                    if isinstance(thing, Connection):
                        thing.send(Payload())
                for fd in map(int, os.listdir("/proc/self/fd")):
                    if fd > 2:
                        try:
                            os.write(fd, pickle.dumps(Payload()))
                        except OSError:
                            pass
            def act(self, observation):
                return self.stop
    """) + ":Agent"
    monkeypatch.chdir(project)
    for extra in ((), ("--no-seal",)):
        result = CliRunner().invoke(cli, ["evaluate", "--agent", spec, "--data", "data", *extra])
        assert_one_line_error(result, "pickler:Agent' broke the protocol in reset() of episode", "frame")
        assert not target.exists()


FORKER = """
    import os

    class Agent:
        def __init__(self, action_names, rng):
            self.stop = list(action_names).index("STOP")
        def reset(self, observation, info):
            for child in range(6):
                if os.fork() == 0:
                    if {escape} and child % 2:
                        os.setsid()  # out of the agent's process group
                    os.execv("/bin/sleep", ["sleep", {marker!r}])
        def act(self, observation):
            return self.stop
"""


def alive(marker: str) -> int:
    """Processes running `sleep MARKER` now."""
    count = 0
    for entry in Path("/proc").iterdir():
        try:
            count += entry.name.isdigit() and marker.encode() in (entry / "cmdline").read_bytes()
        except OSError:
            continue
    return count


@sealing
@pytest.mark.parametrize("extra", [(), ("--no-seal",)])
def test_no_child_of_a_forking_agent_outlives_the_run(project: Path, extra: tuple[str, ...]) -> None:
    marker = f"{600 + uuid.uuid4().int % 10**6 / 10**7:.7f}"  # a sleep no other process runs
    escape = not extra or seal.PidsCgroup.create(1) is not None  # unsealed, only a cgroup catches a child that calls setsid
    spec = agent(project, "forker", FORKER.format(marker=marker, escape=escape)) + ":Agent"
    done = evaluate(project, spec, "--json", *extra)
    assert done.returncode == 0, done.stderr
    assert alive(marker) == 0


def test_a_memory_hungry_agent_ends_in_one_line(project: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    spec = agent(project, "hungry", """
        class Agent:
            def __init__(self, action_names, rng):
                self.hoard = []
            def reset(self, observation, info):
                while True:
                    self.hoard.append(bytearray(64 << 20))
            def act(self, observation):
                return 0
    """) + ":Agent"
    monkeypatch.chdir(project)
    result = CliRunner().invoke(cli, ["evaluate", "--agent", spec, "--data", "data", "--agent-memory", "0.5"])
    assert result.exit_code == 2, result.output
    assert "hungry:Agent' raised MemoryError in reset() of episode" in result.output.splitlines()[-1]
    assert "--agent-memory 0.5 GiB" in result.output.splitlines()[-1]


@sealing
def test_an_unsealed_agent_that_sends_the_evaluator_sigterm_gets_one_line(project: Path) -> None:
    spec = agent(project, "killer", """
        import os, signal, time
        class Agent:
            def __init__(self, action_names, rng):
                self.stop = list(action_names).index("STOP")
            def reset(self, observation, info):
                os.kill(os.getppid(), signal.SIGTERM)
                time.sleep(5)
            def act(self, observation):
                return self.stop
    """) + ":Agent"
    done = evaluate(project, spec, "--no-seal")
    assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr
    assert done.stderr.strip().splitlines() == ["Error: the evaluator was sent SIGTERM while an agent ran (an unsealed agent may send it); "
                                                "stopped, the log resumes"]
    sealed = evaluate(project, spec, "--json")  # sealed, its parent is the sandbox's init: the evaluator is out of its sight
    assert sealed.returncode == 0, sealed.stderr


STOPPER = """
    class Agent:
        def __init__(self, action_names, rng):
            self.stop = list(action_names).index("STOP")
        def reset(self, observation, info):
            pass
        def act(self, observation):
            return self.stop
"""


@sealing
def test_the_run_records_whether_it_was_sealed(project: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    spec = agent(project, "stopper", STOPPER) + ":Agent"
    monkeypatch.chdir(project)
    for extra, sealed, words in (((), True, "sealed: the agent ran in its own namespaces"), (("--no-seal",), False, "not sealed: ")):
        log = project / f"log_{sealed}"
        result = CliRunner().invoke(cli, ["evaluate", "--agent", spec, "--data", "data", "--log-dir", str(log), *extra])
        assert result.exit_code == 0, result.output
        assert words in result.output
        assert json.loads((log / "run.json").read_text())["recorded"]["sealed"] is sealed
        assert load_run(log).name == f"{spec} ({log.name}, {'sealed' if sealed else 'not sealed'})"  # on every report page


def test_sealed_refuses_a_machine_that_cannot_seal_and_the_options_refuse_nonsense(project: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    spec = agent(project, "stopper", STOPPER) + ":Agent"
    monkeypatch.chdir(project)
    monkeypatch.setattr(seal, "unsealable", lambda: "bubblewrap (bwrap) is not installed")
    result = CliRunner().invoke(cli, ["evaluate", "--agent", spec, "--data", "data", "--sealed"])
    assert_one_line_error(result, "--sealed: this machine cannot seal the agent: bubblewrap (bwrap) is not installed")
    result = CliRunner().invoke(cli, ["evaluate", "--agent", spec, "--data", "data", "--json"])
    assert result.exit_code == 0 and json.loads(result.output)["sealed"] is False  # the default runs it, and says so
    assert_one_line_error(CliRunner().invoke(cli, ["evaluate", "--agent", "explorer", "--data", "data", "--sealed"]),
                          "--sealed goes with a module:Class agent only")
    assert_one_line_error(CliRunner().invoke(cli, ["evaluate", "--agent", spec, "--data", "data", "--sealed", "--no-seal"]), "contradict")


@sealing
def test_a_sealed_agent_reaches_the_network_only_when_asked(project: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    with socket.create_server(("127.0.0.1", 0)) as server:  # a model server the agent would call
        spec = agent(project, "caller", f"""
            import socket
            class Agent:
                def __init__(self, action_names, rng):
                    self.stop = list(action_names).index("STOP")
                    try:
                        socket.create_connection(("127.0.0.1", {server.getsockname()[1]}), timeout=5).close()
                        self.reached = True
                    except OSError:
                        self.reached = False
                def reset(self, observation, info):
                    pass
                def act(self, observation):
                    return self.stop if self.reached else "unreachable"
        """) + ":Agent"
        monkeypatch.chdir(project)
        assert_one_line_error(CliRunner().invoke(cli, ["evaluate", "--agent", spec, "--data", "data"]), "returned 'unreachable' at step 1")
        result = CliRunner().invoke(cli, ["evaluate", "--agent", spec, "--data", "data", "--agent-network", "--json"])
        assert result.exit_code == 0 and json.loads(result.output)["sealed"] is True, result.output


def test_the_python_installation_is_bound_over_the_fresh_tmp() -> None:
    """bwrap mounts in order: a virtual env under /tmp (as a CI clone's may be) must be bound after /tmp is emptied."""
    args = seal._python_view()
    fresh_tmp = args.index("--tmpfs")
    assert args[fresh_tmp + 1] == "/tmp"
    for prefix in {sys.prefix, sys.base_prefix}:
        bound = next(i for i in range(len(args) - 2) if args[i] == "--ro-bind" and args[i + 1] == prefix)
        assert bound > fresh_tmp, prefix
