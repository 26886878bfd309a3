"""Language-model runs that reproduce and cost what they say: reply cache, repeats, run configs, budgets, rates.

Every test talks to a real chat server on 127.0.0.1 (langbench.runs.llm.loopback) that counts its requests.
"""

from __future__ import annotations

import asyncio
import json
import os
import signal
import sqlite3
import subprocess
import sys
import zlib
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from langbench.runs.llm.cache import CACHE_FILE, CacheMode, ReplyCache
from langbench.runs.llm.limits import RateLimit
from langbench.runs.llm.loopback import Answer, ChatServer, completion, instruction_of
from langbench.runs.llm.reply import Answer as Reply
from langbench.episodes import Episode
from tests.runs.llm_helpers import evaluate, report_of, stored_plans, trajectories


def timeless(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The records sorted by play, with what may differ between two equal runs left out: timings and the cache flag."""
    for record in records:
        for timing in ("latency", "started", "finished"):
            record.pop(timing, None)
        for request in record["requests"]:
            request.pop("latency")
            request.pop("cached")
    return sorted(records, key=lambda r: (r["episode_id"], r["repeat"]))


def replayer(plans: dict[str, list[str]]) -> Any:
    """Half the episodes right at once, the others after one prose answer (so replan asks twice)."""

    def respond(body: dict[str, Any]) -> Answer:
        instruction = instruction_of(body)
        if zlib.crc32(instruction.encode()) % 2 and not any(m["role"] == "assistant" for m in body["messages"]):
            return "Let me look around first."
        return "\n".join(plans[instruction])

    return respond


def test_a_rerun_with_the_cache_sends_nothing_and_logs_the_same(env_root: Path, env_episodes: list[Episode], tmp_path: Path) -> None:
    cache = ["--cache", str(tmp_path / "cache")]
    with ChatServer(replayer(stored_plans(env_episodes))) as server:
        first = report_of(evaluate(server, env_root, "--json", "--log-dir", str(tmp_path / "a"), *cache))
        asked = len(server.bodies)
        second = report_of(evaluate(server, env_root, "--json", "--log-dir", str(tmp_path / "b"), *cache))
        assert len(server.bodies) == asked  # not one request the second time
        refreshed = report_of(evaluate(server, env_root, "--json", *cache, "--cache-mode", "refresh"))
        assert len(server.bodies) == 2 * asked  # refresh asks every request again
    assert asked > len(env_episodes) and first["run"]["cached_replies"] == 0 and first["run"]["requests_sent"] == asked
    assert second["run"] == {**first["run"], "cached_replies": asked, "requests_sent": 0}
    assert second["splits"]["train"]["cached_replies"] == asked and refreshed["run"]["cached_replies"] == 0
    for report in (first, second):
        report["splits"]["train"].pop("cached_replies")
        report.pop("run")
    assert first == second
    assert timeless(trajectories(tmp_path / "a")) == timeless(trajectories(tmp_path / "b"))
    assert all(r["cached"] for record in trajectories(tmp_path / "b") for r in record["requests"])
    assert json.loads((tmp_path / "b" / "run.json").read_text())["recorded"]["spent"]["cached_replies"] == asked


def test_the_cache_key_holds_every_request_field(env_root: Path, env_episodes: list[Episode], tmp_path: Path) -> None:
    cache = ["--cache", str(tmp_path / "cache"), "--json", "--max-episodes", "2", "--protocol", "plan"]
    with ChatServer(replayer(stored_plans(env_episodes))) as server:
        for extra in ([], ["--seed", "1"], ["--temperature", "0.5"], ["--max-tokens", "50"], ["--seed", "1"]):
            report_of(evaluate(server, env_root, *cache, *extra))
    assert len(server.bodies) == 8  # four distinct request sets, two episodes each; the repeated --seed 1 came from the cache


def test_a_damaged_cache_is_one_error_never_a_wrong_reply(env_root: Path, env_episodes: list[Episode], tmp_path: Path) -> None:
    directory = tmp_path / "cache"
    with ChatServer(replayer(stored_plans(env_episodes))) as server:
        report_of(evaluate(server, env_root, "--json", "--max-episodes", "2", "--cache", str(directory)))
        with sqlite3.connect(directory / CACHE_FILE) as db:  # a reply changed behind the cache's back
            db.execute("UPDATE replies SET value = replace(value, 'nav', 'pick')")
        tampered = evaluate(server, env_root, "--max-episodes", "2", "--cache", str(directory))
        (directory / CACHE_FILE).write_bytes(b"this is not a database" * 100)
        (directory / f"{CACHE_FILE}-wal").unlink(missing_ok=True)
        garbage = evaluate(server, env_root, "--max-episodes", "2", "--cache", str(directory))
        missing = evaluate(server, env_root, "--cache", str(tmp_path / "none"), "--cache-mode", "read-only")
    for result in (tampered, garbage, missing):
        assert result.exit_code == 2 and len(result.output.strip().splitlines()) == 1 and "Traceback" not in result.output
    assert "does not match its checksum" in tampered.output and "not a usable reply cache" in garbage.output
    assert "no reply cache here" in missing.output


def test_repeats_send_their_seeds_and_report_means_with_both_standard_errors(env_root: Path, env_episodes: list[Episode], tmp_path: Path) -> None:
    plans = stored_plans(env_episodes)

    def right(instruction: str, seed: int) -> bool:
        return (zlib.crc32(instruction.encode()) + seed) % 3 != 0

    def respond(body: dict[str, Any]) -> Answer:
        instruction = instruction_of(body)
        return "\n".join(plans[instruction]) if right(instruction, body["seed"]) else "I give up."

    with ChatServer(respond) as server:
        report = report_of(evaluate(server, env_root, "--json", "--protocol", "plan", "--repeats", "3", "--seed", "5",
                                    "--log-dir", str(tmp_path / "log")))
    assert sorted(body["seed"] for body in server.bodies) == sorted([5, 6, 7] * len(env_episodes))
    success = np.array([[right(e.instruction, 5 + r) for e in env_episodes] for r in range(3)], dtype=float)  # repeat x episode
    train = report["splits"]["train"]
    assert train["repeats"] == 3 and train["episodes"] == 3 * len(env_episodes)
    assert train["success_rate"] == pytest.approx(success.mean(), abs=1e-4)
    assert train["success_rate_se_repeats"] == pytest.approx(success.mean(axis=1).std(ddof=1) / np.sqrt(3), abs=1e-4)
    assert train["success_rate_se"] == pytest.approx(success.mean(axis=0).std(ddof=1) / np.sqrt(len(env_episodes)), abs=1e-4)
    records = trajectories(tmp_path / "log")
    assert sorted((r["episode_id"], r["repeat"]) for r in records) == sorted((e.episode_id, r) for e in env_episodes for r in range(3))
    assert all(r["success"] == right(r["instruction"], 5 + r["repeat"]) for r in records)


def test_a_run_from_its_run_json_equals_the_original(env_root: Path, env_episodes: list[Episode], tmp_path: Path) -> None:
    with ChatServer(replayer(stored_plans(env_episodes))) as server:
        original = report_of(evaluate(server, env_root, "--json", "--log-dir", str(tmp_path / "a"), "--seed", "9", "--repeats", "2",
                                      "--max-episodes", "4", "--protocol", "plan", "--temperature", "0.25", "--price-input", "1.5",
                                      "--price-output", "6"))
        asked = [body for body in server.bodies]
        del server.bodies[:]
        again = report_of(evaluate(server, env_root, "--json", "--config", str(tmp_path / "a" / "run.json"), "--log-dir", str(tmp_path / "b")))
        config = json.loads((tmp_path / "a" / "run.json").read_text())
    assert sorted(map(json.dumps, server.bodies)) == sorted(map(json.dumps, asked))  # the same requests, field for field
    assert again == original and timeless(trajectories(tmp_path / "a")) == timeless(trajectories(tmp_path / "b"))
    assert config["repeats"] == 2 and config["price_input"] == 1.5 and config["agent"] == "llm" and "log_dir" not in config
    assert json.loads((tmp_path / "b" / "run.json").read_text()) == {**config, "recorded": json.loads((tmp_path / "b" / "run.json").read_text())["recorded"]}


def test_a_toml_config_and_the_command_line_over_it(env_root: Path, env_episodes: list[Episode], tmp_path: Path) -> None:
    config = tmp_path / "run.toml"
    config.write_text('agent = "llm"\nprotocol = "plan"\nmax-episodes = 3\nseed = 4\nsplit = "train"\n')
    with ChatServer(replayer(stored_plans(env_episodes))) as server:
        report = report_of(evaluate(server, env_root, "--json", "--config", str(config), "--seed", "8"))
        seeds = {body["seed"] for body in server.bodies}
        (tmp_path / "bad.yaml").write_text("agent: llm\nmodle: gpt\n")
        bad = evaluate(server, env_root, "--config", str(tmp_path / "bad.yaml"))
        (tmp_path / "broken.yaml").write_text("agent: llm\n  model: [\n")
        broken = evaluate(server, env_root, "--config", str(tmp_path / "broken.yaml"))
    assert report["splits"]["train"]["episodes"] == 3 and len(server.bodies) == 3 and seeds == {8}  # plan: one request each
    assert bad.exit_code == 2 and "'modle' is not an option of evaluate" in bad.output
    assert broken.exit_code == 2 and "broken.yaml:2: not valid YAML" in broken.output


def test_the_token_budget_stops_before_it_and_resumes_when_raised(env_root: Path, env_episodes: list[Episode], tmp_path: Path) -> None:
    plans = stored_plans(env_episodes)

    def respond(body: dict[str, Any]) -> Answer:  # usage as the harness estimates it, so each request's cost is known
        prompt = sum(len(m["content"]) for m in body["messages"]) // 4
        return 200, completion("\n".join(plans[instruction_of(body)]), prompt_tokens=prompt, completion_tokens=3)

    log = tmp_path / "log"
    base = ["--protocol", "plan", "--max-tokens", "3", "--json", "--concurrency", "3"]
    common = [*base, "--log-dir", str(log)]
    with ChatServer(respond) as server:
        full = report_of(evaluate(server, env_root, *base))
        per_episode = (full["run"]["total_tokens"]) / len(env_episodes)
        budget = int(4.5 * per_episode)
        del server.bodies[:]
        stopped = evaluate(server, env_root, *common, "--max-total-tokens", str(budget))
        report = report_of(stopped, exit_code=3)
        first, logged = len(server.bodies), len(trajectories(log))
        resumed = report_of(evaluate(server, env_root, *common, "--max-total-tokens", str(10 * budget)))
    assert report["run"]["stopped_by_token_budget"] and report["run"]["total_tokens"] <= budget
    played = report["splits"]["train"]["episodes"]
    assert 3 <= played < len(env_episodes) and first == played == logged
    assert report["run"]["unfinished"] == len(env_episodes) - played
    assert "incomplete:" in stopped.stderr and "--max-total-tokens" in stopped.stderr
    assert len(server.bodies) == len(env_episodes) and resumed["splits"]["train"]["episodes"] == len(env_episodes)
    assert resumed["run"]["total_tokens"] == full["run"]["total_tokens"] and not resumed["run"]["stopped_by_token_budget"]


def test_prices_give_the_cost_of_each_split(env_root: Path, env_episodes: list[Episode]) -> None:
    with ChatServer(replayer(stored_plans(env_episodes))) as server:
        result = evaluate(server, env_root, "--price-input", "2.5", "--price-output", "10", "--max-episodes", "3")
        report = report_of(evaluate(server, env_root, "--json", "--price-input", "2.5", "--price-output", "10", "--max-episodes", "3"))
        lonely = evaluate(server, env_root, "--price-input", "2.5")
    train = report["splits"]["train"]
    assert train["cost"] == pytest.approx((train["prompt_tokens"] * 2.5 + train["completion_tokens"] * 10) / 1e6, abs=1e-6)  # reported to 6 decimals
    assert result.exit_code == 0 and f"{train['cost']:.4f}" in result.output and "cost: at --price-input" in result.output
    assert lonely.exit_code == 2 and "go together" in lonely.output


def test_requests_per_minute_holds_across_episodes_in_flight(env_root: Path, env_episodes: list[Episode]) -> None:
    plans = stored_plans(env_episodes)
    with ChatServer(lambda body: "\n".join(plans[instruction_of(body)])) as server:
        report_of(evaluate(server, env_root, "--json", "--protocol", "plan", "--concurrency", "8", "--requests-per-minute", "360",
                           "--repeats", "2"))
    arrivals = sorted(server.arrivals)
    rate = (len(arrivals) - 1) / (arrivals[-1] - arrivals[0]) * 60
    assert len(arrivals) == 2 * len(env_episodes) and abs(rate / 360 - 1) <= 0.1


def test_tokens_per_minute_holds_across_episodes_in_flight(env_root: Path, env_episodes: list[Episode]) -> None:
    plans = stored_plans(env_episodes)
    spent: list[tuple[float, int]] = []

    def respond(body: dict[str, Any]) -> Answer:  # usage as the harness estimates it
        prompt = sum(len(m["content"]) for m in body["messages"]) // 4
        spent.append((server.arrivals[-1], prompt + 3))
        return 200, completion("\n".join(plans[instruction_of(body)]), prompt_tokens=prompt, completion_tokens=3)

    limit_args = ["--json", "--protocol", "plan", "--max-tokens", "3", "--concurrency", "8"]
    with ChatServer(respond) as server:
        per_request = report_of(evaluate(server, env_root, *limit_args))["run"]["total_tokens"] / len(env_episodes)
        del spent[:]
        limit = 60 * 6 * per_request  # about six requests a second
        report_of(evaluate(server, env_root, *limit_args, "--repeats", "2", "--tokens-per-minute", str(limit)))
    spent.sort()
    rate = sum(tokens for _, tokens in spent[:-1]) / (spent[-1][0] - spent[0][0]) * 60
    assert len(spent) == 2 * len(env_episodes) and abs(rate / limit - 1) <= 0.1


def test_two_processes_write_one_cache_at_once(tmp_path: Path) -> None:
    writer = ("import sys; from pathlib import Path; from langbench.runs.llm.cache import CacheMode, ReplyCache; "
              "from langbench.runs.llm.reply import Answer; cache = ReplyCache(Path(sys.argv[1]), CacheMode.READ_WRITE); "
              "[cache.put(f'{sys.argv[2]}-{i}', Answer(f'nav(sofa) {i}', '', i, 1, 'stop')) for i in range(300)]")
    environment = {**os.environ, "PYTHONPATH": str(Path.cwd())}
    processes = [subprocess.Popen([sys.executable, "-c", writer, str(tmp_path), name], env=environment) for name in ("a", "b")]
    assert [process.wait(timeout=120) for process in processes] == [0, 0]
    cache = ReplyCache(tmp_path, CacheMode.READ_ONLY)
    assert all(cache.get(f"{name}-{i}") == Reply(f"nav(sofa) {i}", "", i, 1, "stop") for name in "ab" for i in range(300))
    assert cache.hits == 600


def test_a_rate_limit_wait_over_a_minute_is_said_when_it_starts() -> None:
    async def second_request(rate: RateLimit, larger: int) -> None:
        await rate.acquire(1)  # the first goes at once
        rate.correct(1, 1 + larger)  # its reply reports `larger` tokens more than estimated
        waiting = asyncio.create_task(rate.acquire(1))
        await asyncio.sleep(0.05)
        assert not waiting.done()
        waiting.cancel()

    for requests, tokens, larger, said in [(0.001, None, 0, "--requests-per-minute 0.001: waiting 1,000.0 minutes"),
                                           (59, None, 0, None), (None, 1.0, 100, "--tokens-per-minute 1: waiting 101.0 minutes"),
                                           (None, 120.0, 100, None)]:
        notes: list[str] = []
        asyncio.run(second_request(RateLimit(requests, tokens, notes.append), larger))
        assert notes == ([f"{said} before the next request"] if said else []), notes


def test_the_long_wait_is_one_line_on_stderr(env_root: Path, env_episodes: list[Episode], tmp_path: Path) -> None:
    plans = stored_plans(env_episodes)
    with ChatServer(lambda body: "\n".join(plans[instruction_of(body)])) as server:
        command = [sys.executable, "-m", "langbench", "evaluate", "--agent", "llm", "--model", "scripted", "--data", str(env_root),
                   "--protocol", "plan", "--concurrency", "1", "--requests-per-minute", "0.5", "--base-url", server.url]
        process = subprocess.Popen(command, env={**os.environ, "PYTHONPATH": str(Path.cwd())}, stdout=subprocess.PIPE,
                                   stderr=subprocess.PIPE, text=True)
        assert process.stderr is not None
        lines = []
        for line in process.stderr:
            lines.extend(part for part in line.replace("\r", "\n").splitlines() if part.strip() and "ep/s" not in part and "ep [" not in part)
            if lines:
                break
        process.send_signal(signal.SIGINT)
        process.communicate(timeout=60)
    assert lines[0] == "--requests-per-minute 0.5: waiting 2.0 minutes before the next request" and len(server.bodies) == 1
