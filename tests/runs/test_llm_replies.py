"""No reply crashes a language-model run, and no server holds one: malformed bodies, drips, floods, streams,
reasoning models, a key in the base URL, honest exit codes and Ctrl-C, against a real server on 127.0.0.1.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from langbench.runs.llm.loopback import Answer, ChatServer, Raw, completion, error, events, instruction_of
from langbench.runs.llm.reply import MAX_TEXT, read_body
from langbench.episodes import Episode
from tests.runs.llm_helpers import KEY, evaluate, report_of, stored_plans, trajectories


def body_with(**message: Any) -> bytes:
    reply = completion("nav(sofa)")
    reply["choices"][0]["message"] = {"role": "assistant", **message}
    return json.dumps(reply).encode()


MALFORMED: dict[str, tuple[Raw, str]] = {
    "empty body": (Raw(b""), "the reply is empty"),
    "not UTF-8": (Raw(b'{"choices": "\xff\xfe"}'), "not UTF-8"),
    "truncated JSON": (Raw(json.dumps(completion("nav(sofa)")).encode()[:60]), "not JSON"),
    "an HTML page from a proxy": (Raw(b"<html><body>502 Bad Gateway</body></html>", "text/html"), "not JSON"),
    "an event stream cut short": (Raw(events("nav(sofa)").body.replace(b"data: [DONE]", b""), "text/event-stream"), "before data: [DONE]"),
    "choices as a string": (Raw(json.dumps({**completion("x"), "choices": "nav(sofa)"}).encode()), "'choices' is str"),
    "a choice without message": (Raw(json.dumps({**completion("x"), "choices": [{"index": 0}]}).encode()), "no 'message' object"),
    "content as an int": (Raw(body_with(content=7)), "'content' is int"),
    "content as a list": (Raw(body_with(content=[{"type": "text", "text": "nav(sofa)"}])), "'content' is list"),
    "prompt_tokens as a string": (Raw(json.dumps({**completion("nav(sofa)"), "usage": {"prompt_tokens": "7", "completion_tokens": 3}}).encode()),
                                  "'usage.prompt_tokens' is str"),
    "a JSON list": (Raw(b"[1, 2]"), "a JSON list"),
}


def failing_first(episodes: list[Episode], bad: Callable[[str], Answer], good: Callable[[str], Answer]) -> Callable[[dict[str, Any]], Answer]:
    """A server that answers `bad` to the first episode always and to the others on their first try, `good` after."""
    doomed = episodes[0].instruction
    calls: dict[str, int] = {}

    def respond(body: dict[str, Any]) -> Answer:
        instruction = instruction_of(body)
        calls[instruction] = calls.get(instruction, 0) + 1
        return bad(instruction) if instruction == doomed or calls[instruction] == 1 else good(instruction)

    return respond


@pytest.mark.parametrize("case", MALFORMED)
def test_a_malformed_reply_is_a_counted_failed_request_not_a_traceback(env_root: Path, env_episodes: list[Episode], tmp_path: Path,
                                                                     case: str) -> None:
    raw, says = MALFORMED[case]
    plans = stored_plans(env_episodes)
    respond = failing_first(env_episodes, lambda instruction: raw, lambda instruction: "\n".join(plans[instruction]))
    with ChatServer(respond) as server:
        result = evaluate(server, env_root, "--json", "--protocol", "plan", "--max-episodes", "3", "--max-tries", "2",
                          "--log-dir", str(tmp_path / "log"))
    assert "Traceback" not in result.output
    report = report_of(result, exit_code=3)  # the doomed episode gave up: the run says it is incomplete
    train = report["splits"]["train"]
    assert train["gave_up"] == 1 and train["success_rate"] == pytest.approx(2 / 3, abs=1e-4)
    assert report["run"]["failed_requests"] == {"malformed reply": 4} and report["run"]["requests_sent"] == 6
    reasons = {r["episode_id"]: r.get("gave_up") for r in trajectories(tmp_path / "log")}
    assert reasons[env_episodes[0].episode_id].startswith("gave up after 2 tries: malformed reply: ") and says in reasons[env_episodes[0].episode_id]
    assert sum(reason is None for reason in reasons.values()) == 2 and "incomplete: 1 episodes gave up" in result.stderr


def test_a_server_that_drips_a_byte_at_a_time_is_bounded_by_the_timeout(env_root: Path, env_episodes: list[Episode]) -> None:
    slow = Raw(json.dumps(completion("nav(sofa)")).encode(), drip=0.5)  # ~300 bytes: 150 s if nothing bounds it
    with ChatServer(lambda body: slow) as server:
        started = time.monotonic()
        result = evaluate(server, env_root, "--json", "--max-episodes", "1", "--timeout", "1", "--max-tries", "2")
        elapsed = time.monotonic() - started
    report = report_of(result, exit_code=3)
    assert report["run"]["failed_requests"] == {"timeout": 2} and len(server.bodies) == 2
    assert elapsed < 30  # two tries of --timeout 1 s, not 2 x 150 s


def test_a_megabyte_reply_is_cut_in_the_conversation_and_the_log(env_root: Path, env_episodes: list[Episode], tmp_path: Path) -> None:
    plans = stored_plans(env_episodes)
    flood = " I will now think out loud." * 40_000  # ~1 MB after the plan

    with ChatServer(lambda body: "\n".join(plans[instruction_of(body)]) + flood) as server:
        report = report_of(evaluate(server, env_root, "--json", "--max-episodes", "3", "--log-dir", str(tmp_path / "log")))
    records = trajectories(tmp_path / "log")
    assert report["splits"]["train"]["success_rate"] == 1.0  # the plan was in the part kept
    assert (tmp_path / "log" / "trajectories.jsonl").stat().st_size < 100_000  # 3 MB of replies; 201 MB of log before the cut
    assert all(len(r["reply"]) == MAX_TEXT and r["reply_characters"] > 1_000_000 for record in records for r in record["requests"])


def test_a_key_in_the_base_url_is_scrubbed_from_run_json(env_root: Path, env_episodes: list[Episode], tmp_path: Path) -> None:
    plans = stored_plans(env_episodes)
    with ChatServer(lambda body: "\n".join(plans[instruction_of(body)])) as server:
        url = server.url.replace("/v1", f"/{KEY}/v1")  # a gateway that takes the key in its path
        args = ["--base-url", url, "--json", "--max-episodes", "2", "--log-dir", str(tmp_path / "log")]
        report = report_of(evaluate(server, env_root, *args, env={"OPENAI_API_KEY": KEY}))
    assert report["splits"]["train"]["success_rate"] == 1.0
    written = "".join(p.read_text() for p in (tmp_path / "log").iterdir())
    assert KEY not in written and "/***/v1" in json.loads((tmp_path / "log" / "run.json").read_text())["base_url"]


def test_a_streaming_only_server(env_root: Path, env_episodes: list[Episode]) -> None:
    plans = stored_plans(env_episodes)

    def respond(body: dict[str, Any]) -> Answer:
        if not body.get("stream"):
            return error(400, "this server only streams: set stream to true")
        return events("\n".join(plans[instruction_of(body)]), prompt_tokens=11, completion_tokens=5)

    with ChatServer(respond) as server:
        refused = evaluate(server, env_root, "--max-episodes", "2")
        report = report_of(evaluate(server, env_root, "--json", "--max-episodes", "4", "--stream"))
    assert refused.exit_code == 2 and "this server only streams" in refused.output
    train = report["splits"]["train"]
    assert train["success_rate"] == 1.0 and train["prompt_tokens"] == 11 * 4 and train["completion_tokens"] == 5 * 4


@pytest.mark.parametrize("streamed", [True, False])
def test_a_reply_cut_mid_body_is_a_failed_request_not_a_traceback(env_root: Path, env_episodes: list[Episode], tmp_path: Path,
                                                                  streamed: bool) -> None:
    plans = stored_plans(env_episodes)

    def whole(instruction: str) -> Raw:
        return events("\n".join(plans[instruction])) if streamed else Raw(json.dumps(completion("\n".join(plans[instruction]))).encode())

    def cut(instruction: str) -> Raw:
        reply = whole(instruction)
        return Raw(reply.body, reply.content_type, cut=len(reply.body) // 2)

    respond = failing_first(env_episodes, cut, whole)
    with ChatServer(respond) as server:
        result = evaluate(server, env_root, "--json", "--protocol", "plan", "--max-episodes", "3", "--max-tries", "2",
                          "--retry-delay", "0", *(["--stream"] if streamed else []), "--log-dir", str(tmp_path / "log"))
    assert "Traceback" not in result.output + result.stderr
    report = report_of(result, exit_code=3)
    assert report["splits"]["train"]["gave_up"] == 1 and report["splits"]["train"]["success_rate"] == pytest.approx(2 / 3, abs=1e-4)
    assert sum(report["run"]["failed_requests"].values()) == 4 and report["run"]["requests_sent"] == 6
    reason = {r["episode_id"]: r.get("gave_up") for r in trajectories(tmp_path / "log")}[env_episodes[0].episode_id]
    assert reason.startswith("gave up after 2 tries: the reply was cut off") and "RemoteProtocolError" in reason


def test_a_stream_sent_unasked_is_read_as_a_reply(env_root: Path, env_episodes: list[Episode]) -> None:
    plans = stored_plans(env_episodes)
    with ChatServer(lambda body: events("\n".join(plans[instruction_of(body)]))) as server:
        report = report_of(evaluate(server, env_root, "--json", "--max-episodes", "3"))
    assert report["splits"]["train"]["success_rate"] == 1.0 and report["run"]["failed_requests"] == {}


@pytest.mark.parametrize("streamed", [False, True])
def test_a_reasoning_reply_reads_the_plan_from_content_and_empty_content_is_a_format_error(
        env_root: Path, env_episodes: list[Episode], tmp_path: Path, streamed: bool) -> None:
    plans = stored_plans(env_episodes)
    musing = "Maybe pick(apple) first? No: nav(sofa)."  # skills in the reasoning are not the plan

    def respond(body: dict[str, Any]) -> Answer:
        instruction = instruction_of(body)
        first = not any(m["role"] == "assistant" for m in body["messages"])
        content = "" if first else "\n".join(plans[instruction])
        if streamed:
            return events(content, reasoning=musing)
        return Raw(body_with(content=content or None, reasoning_content=musing))

    with ChatServer(respond) as server:
        report = report_of(evaluate(server, env_root, "--json", "--max-episodes", "3", "--log-dir", str(tmp_path / "log")))
    train = report["splits"]["train"]
    assert train["success_rate"] == 1.0 and train["format_errors"] == 3  # each first, empty answer fed back once
    for record in trajectories(tmp_path / "log"):
        assert record["requests"][0]["skills"] == [] and record["requests"][0]["reasoning"] == musing
        assert record["messages"][2]["content"].startswith("I could not read a skill")  # after the instruction and the empty answer


@pytest.mark.parametrize("streamed", [False, True])
@pytest.mark.parametrize("opened", ["<think>", ""])  # "": the chat template opened the block in the prompt (DeepSeek-R1)
def test_thinking_inside_the_content_is_logged_as_reasoning_and_not_read_as_the_plan(
        env_root: Path, env_episodes: list[Episode], tmp_path: Path, streamed: bool, opened: str) -> None:
    plans = stored_plans(env_episodes)
    musing = "Maybe pick(apple) first? No: nav(sofa), then STOP."  # every line a skill, were it parsed

    def respond(body: dict[str, Any]) -> Answer:
        content = f"{opened}\n{musing}\n</think>\n" + "\n".join(plans[instruction_of(body)])
        return events(content) if streamed else Raw(body_with(content=content))

    with ChatServer(respond) as server:
        report = report_of(evaluate(server, env_root, "--json", "--max-episodes", "3", "--protocol", "plan", "--log-dir", str(tmp_path / "log")))
    assert report["splits"]["train"]["success_rate"] == 1.0 and report["splits"]["train"]["format_errors"] == 0
    by_instruction = {e.episode_id: e for e in env_episodes}
    for record in trajectories(tmp_path / "log"):
        request = record["requests"][0]
        assert request["reasoning"] == musing and "think>" not in request["reply"]
        assert request["skills"][:len(by_instruction[record["episode_id"]].plan)] == by_instruction[record["episode_id"]].plan


def test_an_unclosed_think_block_is_all_reasoning() -> None:
    answer = read_body(json.dumps({"choices": [{"message": {"content": "nav(sofa)\n<think>pick(apple) and then"}}]}).encode())
    assert (answer.text.strip(), answer.reasoning) == ("nav(sofa)", "pick(apple) and then")
    both = read_body(json.dumps({"choices": [{"message": {"content": "<THINK>a</THINK>nav(sofa)", "reasoning_content": "r"}}]}).encode())
    assert (both.text, both.reasoning) == ("nav(sofa)", "r\na")


def test_every_episode_given_up_exits_non_zero_and_says_so(env_root: Path) -> None:
    with ChatServer(lambda body: (429, {"error": {"message": "quota exceeded", "type": "rate_limit", "code": None}})) as server:
        result = evaluate(server, env_root, "--max-episodes", "2", "--max-tries", "2", "--retry-delay", "0")
    assert result.exit_code == 3 and "0.0%" in result.stdout
    assert result.stderr.startswith("incomplete: 2 episodes gave up") and "HTTP 429" in result.stderr


def test_ctrl_c_prints_one_line_and_the_log_resumes(env_root: Path, env_episodes: list[Episode], tmp_path: Path) -> None:
    plans = stored_plans(env_episodes)
    release = threading.Event()

    def stalling(body: dict[str, Any]) -> Answer:
        if len(server.bodies) > 4:
            release.wait(30)  # later requests hang until the run is interrupted
        return "\n".join(plans[instruction_of(body)])

    log = tmp_path / "log"
    with ChatServer(stalling) as server:
        command = [sys.executable, "-m", "langbench", "evaluate", "--agent", "llm", "--model", "scripted", "--data", str(env_root),
                   "--protocol", "plan", "--concurrency", "3", "--log-dir", str(log), "--base-url", server.url]
        process = subprocess.Popen(command, env={**os.environ, "PYTHONPATH": str(Path.cwd())}, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and len(server.bodies) < 7:
            time.sleep(0.05)
        process.send_signal(signal.SIGINT)
        _, stderr = process.communicate(timeout=60)
        release.set()
        finished = {r["episode_id"] for r in trajectories(log)}
        del server.bodies[:]
        report = report_of(evaluate(server, env_root, "--json", "--protocol", "plan", "--log-dir", str(log)))
    lines = [line for line in stderr.decode().splitlines() if line.strip() and "ep/s" not in line and "ep [" not in line]
    assert process.returncode == 130 and len(lines) == 1 and lines[0].startswith("interrupted: the finished episodes are in")
    assert 4 <= len(finished) < len(env_episodes) and report["splits"]["train"]["episodes"] == len(env_episodes)
    assert sorted(instruction_of(b) for b in server.bodies) == sorted(e.instruction for e in env_episodes if e.episode_id not in finished)
