"""`evaluate --agent llm` against a real chat server on 127.0.0.1, through the real openai client.

The server (langbench.runs.llm.loopback) plays scripted replies keyed by the episode's instruction.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
import zlib
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from click.testing import CliRunner

from langbench.cli import cli
from langbench.runs.llm.prompt import INSTRUCTION, Prompt
from langbench.episodes import Episode
from langbench.pipeline.generate import GenerateSettings, generate_split
from langbench.episodes.splits import load_splits
from langbench.world import load_catalogue
from langbench.runs.llm.loopback import Answer, ChatServer, error, instruction_of
from tests.runs.llm_helpers import KEY, evaluate, report_of, stored_plans

CATALOGUE = load_catalogue()


def paper_syntax(skill: str) -> str:
    """A stored skill written as the paper's prompt writes it: navigate("black table"), open_fridge(), ..."""
    kind, argument = skill[:-1].split("(")
    noun = CATALOGUE.categories[argument].noun if kind == "pick" else CATALOGUE.receptacles[argument].noun
    if kind in ("open", "close"):
        return f"{kind}_fridge()" if argument == "fridge" else f'{kind}_cabinet("{noun}")'
    return {"nav": f'navigate("{noun}")', "pick": f'pick("{noun}")', "place": f'place_on_recep("{noun}")'}[kind]


@pytest.mark.parametrize("protocol", ["plan", "replan"])
def test_the_stored_plans_in_the_papers_syntax_reach_full_success(env_root: Path, env_episodes: list[Episode], protocol: str) -> None:
    plans = stored_plans(env_episodes)

    def respond(body: dict[str, Any]) -> Answer:
        return "plan = [" + ", ".join(map(paper_syntax, plans[instruction_of(body)])) + ", STOP]"

    with ChatServer(respond) as server:
        report = report_of(evaluate(server, env_root, "--protocol", protocol, "--json"))
    train = report["splits"]["train"]
    assert train["success_rate"] == 1.0 and train["episodes"] == len(env_episodes) and train["format_errors"] == 0
    assert train["efficiency"] == pytest.approx(sum(1 - len(e.plan) / 32 for e in env_episodes) / len(env_episodes), abs=1e-4)
    assert train["prompt_tokens"] == 7 * len(env_episodes) and report["privileged"] is False
    assert len(server.bodies) == len(env_episodes)  # one request each: the plan succeeds at once


ANSWER_FORMS: dict[str, Callable[[list[str]], str]] = {
    "environment names": lambda plan: "\n".join([*plan, "STOP"]),
    "paper calls in a plan list": lambda plan: "plan = [" + ", ".join(map(paper_syntax, plan)) + ", STOP]",
    "code fence": lambda plan: "```python\n" + "\n".join(map(paper_syntax, plan)) + "\n```",
    "numbered with comments": lambda plan: "\n".join(f"{i}. {s}  # step {i}" for i, s in enumerate(plan, 1)) + "\nSTOP // done",
    "display names with spaces": lambda plan: ", ".join(s.replace("_", " ") for s in plan),
}


@pytest.mark.parametrize("form", ANSWER_FORMS)
def test_every_answer_form_through_the_server(env_root: Path, env_episodes: list[Episode], form: str) -> None:
    plans = stored_plans(env_episodes)
    with ChatServer(lambda body: ANSWER_FORMS[form](plans[instruction_of(body)])) as server:
        report = report_of(evaluate(server, env_root, "--json", "--protocol", "plan", "--max-episodes", "4"))
    assert report["splits"]["train"]["success_rate"] == 1.0 and report["splits"]["train"]["format_errors"] == 0


@pytest.mark.parametrize("protocol", ["plan", "replan"])
def test_a_reply_without_a_skill_is_a_format_error_and_the_run_goes_on(env_root: Path, protocol: str) -> None:
    with ChatServer(lambda body: "I am not sure what to do here.") as server:
        report = report_of(evaluate(server, env_root, "--json", "--protocol", protocol, "--max-episodes", "2"))
    train = report["splits"]["train"]
    assert train["success_rate"] == 0.0 and train["episodes"] == 2
    assert train["format_errors"] == (2 if protocol == "plan" else 2 * 32)  # replan asks again until the budget of requests
    assert len(server.bodies) == train["format_errors"]
    assert train["failures"] == {"format_error": 2}


def scripted_chat(plans: dict[str, list[str]]) -> Callable[[dict[str, Any]], Answer]:
    """Deterministic per episode: a third answer right, a third start with prose, a third with an impossible skill."""

    def respond(body: dict[str, Any]) -> Answer:
        instruction, turn = instruction_of(body), sum(m["role"] == "assistant" for m in body["messages"])
        kind = zlib.crc32(instruction.encode()) % 3
        if turn == 0 and kind == 1:
            return "Let me think about where the object could be."
        if turn == 0 and kind == 2:
            return "pick(apple)\nnav(sofa)"
        return "\n".join(plans[instruction])

    return respond


def test_replan_feeds_back_failures_and_format_errors(env_root: Path, env_episodes: list[Episode], tmp_path: Path) -> None:
    plans = stored_plans(env_episodes)
    with ChatServer(scripted_chat(plans)) as server:
        report = report_of(evaluate(server, env_root, "--protocol", "replan", "--json", "--log-dir", str(tmp_path / "log")))
    kinds = [zlib.crc32(e.instruction.encode()) % 3 for e in env_episodes]
    assert report["splits"]["train"]["success_rate"] == 1.0
    assert report["splits"]["train"]["format_errors"] == kinds.count(1)
    records = {r["episode_id"]: r for r in map(json.loads, (tmp_path / "log" / "trajectories.jsonl").read_text().splitlines())}
    for episode, kind in zip(env_episodes, kinds):
        record = records[episode.episode_id]
        assert record["success"] and len(record["requests"]) == (1 if kind == 0 else 2)
        if kind == 2:
            follow = record["messages"][2]["content"]  # the system prompt is in run.json, not in the record
            assert record["messages"][2]["role"] == "user" and "pick(apple) failed" in follow and follow.endswith("Give a new plan from here.")
            assert record["steps"][0] == {**record["steps"][0], "skill": "pick(apple)", "valid": False, "failure": "at_start"}
        if kind == 1:
            assert record["messages"][2]["content"].startswith("I could not read a skill") and record["format_errors"] == 1
            assert record["requests"][0]["format_error"] and not record["requests"][1]["format_error"]


def test_plan_asks_once_and_counts_what_fails(env_root: Path, env_episodes: list[Episode]) -> None:
    plans = stored_plans(env_episodes)
    with ChatServer(scripted_chat(plans)) as server:
        report = report_of(evaluate(server, env_root, "--protocol", "plan", "--json"))
    kinds = [zlib.crc32(e.instruction.encode()) % 3 for e in env_episodes]
    assert len(server.bodies) == len(env_episodes)
    assert report["splits"]["train"]["success_rate"] == pytest.approx(kinds.count(0) / len(kinds), abs=1e-4)
    assert report["splits"]["train"]["format_errors"] == kinds.count(1)


def executed_skills(record: dict[str, Any]) -> list[str]:
    """What the replies asked for, each reply's plan cut off after its first invalid skill (replan asks anew there)."""
    steps, executed = iter(record["steps"]), []
    for request in record["requests"]:
        for skill in request["skills"]:
            step = next(steps, None)
            if step is None:
                return executed
            executed.append(skill)
            if not step["valid"]:
                break
    return executed


def test_the_log_holds_every_request_and_the_settings(env_root: Path, env_episodes: list[Episode], tmp_path: Path) -> None:
    plans = stored_plans(env_episodes)
    with ChatServer(scripted_chat(plans)) as server:
        report_of(evaluate(server, env_root, "--json", "--log-dir", str(tmp_path / "log"), "--seed", "3", "--max-episodes", "4",
                           env={"OPENAI_API_KEY": KEY}))
        sent = server.bodies
    run = json.loads((tmp_path / "log" / "run.json").read_text())
    assert run["model"] == "scripted" and run["protocol"] == "replan" and run["seed"] == 3 and run["temperature"] == 0.0
    recorded = run["recorded"]
    assert run["base_url"].startswith(server.url) and len(recorded["model"]["prompt_digest"]) == 64 and "langbench_version" in recorded
    assert recorded["seed"] == 3 and recorded["model"]["model"] == "scripted" and recorded["model"]["base_url"].startswith(server.url)
    assert recorded["spent"]["requests_sent"] == len(sent) and recorded["spent"]["cached_replies"] == 0
    lines = (tmp_path / "log" / "trajectories.jsonl").read_text().splitlines()
    records = [json.loads(line) for line in lines]
    assert sorted(r["episode_id"] for r in records) == sorted(e.episode_id for e in env_episodes[:4])
    for record in records:
        bodies = iter([body for body in sent if instruction_of(body) == record["instruction"]])
        episode = next(e for e in env_episodes if e.episode_id == record["episode_id"])
        assert record["split"] == "train" and record["instruction"] == episode.instruction
        assert record["messages"][0]["content"] == INSTRUCTION.format(instruction=episode.instruction)
        assert record["house_id"] == episode.house_id and record["goal_pddl"] == episode.goal_pddl and record["reference_steps"] == len(episode.plan)
        assert record["steps_taken"] == len(record["steps"]) and record["end"] == ("success" if record["success"] else record["end"])
        assert record["started"] <= record["finished"]
        for request in record["requests"]:
            body = next(bodies)
            system = Prompt(recorded["model"]["prompt_template"]).messages(episode, load_catalogue())[0]
            assert body["messages"] == [system, *record["messages"][:request["sent"] - 1]] and body["seed"] == 3 and body["model"] == "scripted"
            assert request["prompt_tokens"] == 7 and request["completion_tokens"] == 3 and request["latency"] > 0
            assert request["finish_reason"] == "stop"
        assert [s["skill"] for s in record["steps"]] == executed_skills(record)
        assert all(isinstance(s["feedback"], str) and "reward" in s for s in record["steps"])
    everything = "".join(p.read_text() for p in (tmp_path / "log").iterdir())
    assert KEY not in everything


def test_500_and_429_are_retried_and_a_dead_episode_counts_as_failed(env_root: Path, env_episodes: list[Episode], tmp_path: Path) -> None:
    plans = stored_plans(env_episodes)
    seen: dict[str, int] = {}
    doomed = env_episodes[1].instruction

    def respond(body: dict[str, Any]) -> Answer:
        instruction = instruction_of(body)
        seen[instruction] = seen.get(instruction, 0) + 1
        if instruction == doomed:
            return error(503, "overloaded")
        if seen[instruction] <= 2:
            return error(500 if seen[instruction] == 1 else 429, "try again")
        return "\n".join(plans[instruction])

    with ChatServer(respond) as server:
        result = evaluate(server, env_root, "--json", "--max-tries", "3", "--concurrency", "1", "--log-dir", str(tmp_path / "log"))
        report = report_of(result, exit_code=3)  # a play that gave up: the score is not the model's
    assert result.stderr.strip() == result.stderr.strip().splitlines()[0] and "incomplete: 1 episodes gave up" in result.stderr
    train = report["splits"]["train"]
    assert train["success_rate"] == pytest.approx((len(env_episodes) - 1) / len(env_episodes)) and train["gave_up"] == 1
    assert seen[doomed] == 3 and all(seen[e.instruction] == 3 for e in env_episodes)
    records = {r["episode_id"]: r for r in map(json.loads, (tmp_path / "log" / "trajectories.jsonl").read_text().splitlines())}
    dead = records[env_episodes[1].episode_id]
    assert not dead["success"] and "HTTP 503" in dead["gave_up"] and "3 tries" in dead["gave_up"]
    assert dead["end"] == "gave_up" and dead["label"] == "gave_up" and train["failures"] == {"gave_up": 1}
    assert records[env_episodes[0].episode_id]["retries"] == 2 and records[env_episodes[0].episode_id]["success"]
    with ChatServer(lambda body: "\n".join(plans[instruction_of(body)])) as server:  # the outage is over
        again = report_of(evaluate(server, env_root, "--json", "--concurrency", "1", "--log-dir", str(tmp_path / "log")))
        asked = {instruction_of(body) for body in server.bodies}
    assert asked == {doomed} and again["splits"]["train"]["success_rate"] == 1.0  # only the abandoned episode is asked again


def test_max_tokens_reaches_the_server(env_root: Path, env_episodes: list[Episode]) -> None:
    plans = stored_plans(env_episodes)
    with ChatServer(lambda body: "\n".join(plans[instruction_of(body)])) as server:
        report_of(evaluate(server, env_root, "--json", "--max-episodes", "1", "--max-tokens", "64"))
        assert server.bodies and all(body["max_tokens"] == 64 for body in server.bodies)


def test_a_request_the_server_refuses_from_the_start_stops_the_run_in_one_line(env_root: Path, env_episodes: list[Episode], tmp_path: Path) -> None:
    plans = stored_plans(env_episodes)

    def respond(body: dict[str, Any]) -> Answer:  # a proxy that answers 400 for a wrong key, and refuses temperature 0.5
        if body["temperature"] == 0.5:
            return error(400, "Invalid API key in the Authorization header")
        return "\n".join(plans[instruction_of(body)])

    log = tmp_path / "log"
    with ChatServer(respond) as server:
        result = evaluate(server, env_root, "--max-tries", "2", "--temperature", "0.5", "--log-dir", str(log))
        corrected = evaluate(server, env_root, "--json", "--max-episodes", "2", "--log-dir", str(log))
    assert result.exit_code == 2 and "refused the first request with HTTP 400: Invalid API key in the Authorization header" in result.output
    assert len(result.output.strip().splitlines()) == 1 and "Traceback" not in result.output
    # the refused run finished no episode, so its directory locks nothing: the corrected rerun goes on there
    assert report_of(corrected)["splits"]["train"]["success_rate"] == 1.0
    assert json.loads((log / "run.json").read_text())["recorded"]["model"]["temperature"] == 0.0


def test_a_log_of_another_dataset_is_refused(env_root: Path, env_episodes: list[Episode], tmp_path: Path) -> None:
    other = tmp_path / "other"
    generate_split(GenerateSettings(load_splits()["train"], episodes=2, seed=12, workers=1, shard_size=2), other / "train")
    log = tmp_path / "log"
    plans = stored_plans(env_episodes)
    with ChatServer(lambda body: "\n".join(plans.get(instruction_of(body), ["STOP"]))) as server:
        report_of(evaluate(server, env_root, "--json", "--log-dir", str(log), "--max-episodes", "2"))
        result = evaluate(server, other, "--log-dir", str(log))
    assert result.exit_code == 2 and "holds a run over another 'train' split" in result.output


@pytest.mark.parametrize(("status", "says"), [(401, "refused the credentials"), (404, "model 'scripted'")])
def test_auth_and_unknown_model_stop_the_run_in_one_line(env_root: Path, tmp_path: Path, status: int, says: str) -> None:
    with ChatServer(lambda body: error(status, f"Incorrect API key provided: {KEY}")) as server:
        result = evaluate(server, env_root, "--log-dir", str(tmp_path / "log"), env={"OPENAI_API_KEY": KEY})
        assert server.headers[0]["authorization"] == f"Bearer {KEY}"  # the key was sent ...
    assert result.exit_code == 2 and says in result.output and len(result.output.strip().splitlines()) == 1
    assert KEY not in result.output and "Traceback" not in result.output  # ... and never shown
    assert KEY not in "".join(p.read_text() for p in (tmp_path / "log").iterdir())


def test_results_do_not_depend_on_the_concurrency(env_root: Path, env_episodes: list[Episode], tmp_path: Path) -> None:
    plans = stored_plans(env_episodes)
    outputs, logs = [], []
    for concurrency in ("1", "8"):
        with ChatServer(scripted_chat(plans)) as server:
            log = tmp_path / concurrency
            outputs.append(report_of(evaluate(server, env_root, "--json", "--concurrency", concurrency, "--log-dir", str(log))))
        records = [json.loads(line) for line in (log / "trajectories.jsonl").read_text().splitlines()]
        for record in records:
            record.pop("started"), record.pop("finished")
            for request in record["requests"]:
                request.pop("latency")
        logs.append(sorted(records, key=lambda r: r["episode_id"]))
    assert outputs[0] == outputs[1] and logs[0] == logs[1]


def test_a_killed_run_resumes_and_other_settings_are_refused(env_root: Path, env_episodes: list[Episode], tmp_path: Path) -> None:
    plans = stored_plans(env_episodes)
    answered: list[str] = []
    hang = threading.Event()

    def stalling(body: dict[str, Any]) -> Answer:
        instruction = instruction_of(body)
        if instruction not in answered and len(answered) >= 5:
            hang.wait(30)  # the sixth episode never gets its answer before the kill
        answered.append(instruction)
        return "\n".join(plans[instruction])

    log = tmp_path / "log"
    command = [sys.executable, "-m", "langbench", "evaluate", "--agent", "llm", "--model", "scripted", "--data", str(env_root),
               "--concurrency", "1", "--log-dir", str(log), "--json"]
    with ChatServer(stalling) as server:
        environment = {**os.environ, "PYTHONPATH": str(Path.cwd()), "OPENAI_API_KEY": KEY}
        process = subprocess.Popen([*command, "--base-url", server.url], env=environment, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and len((log / "trajectories.jsonl").read_text().splitlines() if (log / "trajectories.jsonl").exists() else []) < 5:
            time.sleep(0.05)
        process.send_signal(signal.SIGKILL)
        process.wait()
        hang.set()
        with (log / "trajectories.jsonl").open("a") as stream:
            stream.write('{"episode_id": "torn')  # what a kill in the middle of a write leaves
    assert len((log / "trajectories.jsonl").read_text().splitlines()) == 6  # five records and a torn line

    done_first = {json.loads(line)["instruction"] for line in (log / "trajectories.jsonl").read_text().splitlines()[:5]}
    with ChatServer(lambda body: "\n".join(plans[instruction_of(body)])) as server:  # a new server on another port
        report = report_of(evaluate(server, env_root, "--log-dir", str(log), "--json", "--concurrency", "1", env={"OPENAI_API_KEY": KEY}))
        asked = [instruction_of(body) for body in server.bodies]
        refused = evaluate(server, env_root, "--log-dir", str(log), "--protocol", "plan")
    assert report["splits"]["train"]["success_rate"] == 1.0 and report["splits"]["train"]["episodes"] == len(env_episodes)
    assert sorted(asked) == sorted(e.instruction for e in env_episodes if e.instruction not in done_first)
    records = [json.loads(line) for line in (log / "trajectories.jsonl").read_text().splitlines()]
    assert sorted(r["episode_id"] for r in records) == sorted(e.episode_id for e in env_episodes)
    assert refused.exit_code == 2 and "protocol='replan'" in refused.output and len(refused.output.strip().splitlines()) == 1


def test_a_server_that_is_not_there_stops_the_run_in_one_line(env_root: Path) -> None:
    import socket

    with socket.socket() as probe:  # a port nobody listens on
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    args = ["evaluate", "--agent", "llm", "--model", "m", "--base-url", f"http://127.0.0.1:{port}/v1", "--data", str(env_root),
            "--retry-delay", "0.01", "--max-tries", "2"]
    result = CliRunner().invoke(cli, args)
    assert result.exit_code == 2 and "cannot reach the server after 2 tries" in result.output
    assert len(result.output.strip().splitlines()) == 1


def test_a_damaged_log_is_refused_in_one_line(env_root: Path, env_episodes: list[Episode], tmp_path: Path) -> None:
    plans = stored_plans(env_episodes)
    log = tmp_path / "log"
    with ChatServer(lambda body: "\n".join(plans[instruction_of(body)])) as server:
        report_of(evaluate(server, env_root, "--json", "--log-dir", str(log), "--max-episodes", "2"))
        lines = (log / "trajectories.jsonl").read_text().splitlines()
        (log / "trajectories.jsonl").write_text('{"split": "train"}\n' + "\n".join(lines) + "\n")
        result = evaluate(server, env_root, "--log-dir", str(log))
    assert result.exit_code == 2 and "trajectories.jsonl:1: not a trajectory record" in result.output


def test_a_429_retry_after_is_honoured(env_root: Path, env_episodes: list[Episode]) -> None:
    plans = stored_plans(env_episodes)

    def respond(body: dict[str, Any]) -> Answer:
        if len(server.bodies) == 1:
            return 429, {"error": {"message": "slow down", "type": "rate_limit", "code": None}}, {"Retry-After": "0.4"}
        return "\n".join(plans[instruction_of(body)])

    with ChatServer(respond) as server:
        report = report_of(evaluate(server, env_root, "--json", "--max-episodes", "1", "--retry-delay", "0"))
    assert report["splits"]["train"]["success_rate"] == 1.0
    assert len(server.arrivals) == 2 and server.arrivals[1] - server.arrivals[0] >= 0.4  # waited as asked, not 0 s
