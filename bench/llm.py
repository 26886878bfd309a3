"""The language-model harness's own cost, against a loopback chat server, as ratios measured in the same run.

    python bench/llm.py [--episodes 48] [--latency 0.1] [--baseline CHECKOUT] [--repeats 5]

Each figure is marginal: a run over all episodes minus a run over the first one, so the per-run
setup (catalogue, client, connection) is left out and only the per-episode cost is compared.
1. Zero model latency: seconds per executed skill of `evaluate --agent llm` (openai client, HTTP on
   127.0.0.1, parsing, logging-free scoring) against a plain `env.step` replaying the same skills.
   Two answer styles: the whole stored plan in one reply (plan protocol), and one skill per reply
   (replan protocol, the worst case: one request per skill).
2. Simulated latency (the server sleeps before each reply): episodes/s at concurrency 1 and 16.
3. The reply cache (--cache): microseconds per request answered from the cache, and per request sent and
   stored, against a plain request to the loopback server without a cache (the baseline).
4. With --baseline CHECKOUT: CPU seconds per skill of the whole harness (client, server thread, env, scoring)
   over the episodes, plan and replan, each in a fresh process under this tree's code and under the
   checkout's, alternating, best of --repeats: CPU time, so that a shared machine's load weighs less.
The loopback server is langbench.runs.llm.loopback (also the tests'): a real socket and real HTTP.
"""

from __future__ import annotations

import argparse
import asyncio
import tempfile
import time
from pathlib import Path
from typing import Any

from langbench.env import LanguageRearrangementEnv
from langbench.env.dataset import EpisodeStore
from langbench.runs.llm import ClientSettings, LLMPlayer, LLMRun, Protocol
from langbench.runs.loop import evaluate
from langbench.runs.llm.cache import CacheMode, ReplyCache
from langbench.runs.llm.client import ChatClient
from langbench.pipeline.generate import GenerateSettings, generate_split
from langbench.episodes.splits import load_splits
from langbench.world import load_catalogue
from langbench.runs.llm.loopback import ChatServer, instruction_of

CATALOGUE = load_catalogue()


def marginal(directory: Path, plans: dict[str, list[str]], protocol: Protocol, one_per_reply: bool, concurrency: int, latency: float) -> float:
    """Seconds for all episodes but the first: a full run minus a one-episode run."""
    return harness(directory, plans, protocol, one_per_reply, concurrency, latency) - harness(directory, plans, protocol, one_per_reply, concurrency, latency, 1)


def plain_steps(directory: Path, plans: list[list[str]], repeats: int) -> tuple[float, int]:
    """Seconds and skills for env.reset + env.step over every stored plan, `repeats` times (compiled cache warm)."""
    env = LanguageRearrangementEnv(directory)
    index = {name: i for i, name in enumerate(env.action_names)}
    actions = [[index[s] for s in plan] for plan in plans]
    started, skills = time.perf_counter(), 0
    for _ in range(repeats):
        for number, plan in enumerate(actions):
            env.reset(options={"episode_index": number})
            for action in plan:
                env.step(action)
            skills += len(plan)
    return time.perf_counter() - started, skills


def harness(directory: Path, plans: dict[str, list[str]], protocol: Protocol, one_per_reply: bool, concurrency: int, latency: float,
            episodes: int | None = None) -> float:
    """Seconds for the loop over the first `episodes` with the language-model player, with a server that answers each episode from its stored plan."""

    def respond(body: dict[str, Any]) -> str:
        plan = plans[instruction_of(body)]
        if not one_per_reply:
            return "\n".join(plan)
        turn = sum(m["role"] == "assistant" for m in body["messages"])
        return plan[turn] if turn < len(plan) else "STOP"

    with ChatServer(respond, latency=latency) as server:
        run = LLMRun(ClientSettings(model="loopback", base_url=server.url, retry_delay=0.01), protocol, concurrency=concurrency)
        started = time.perf_counter()
        result = evaluate(directory, LLMPlayer(run, CATALOGUE), max_episodes=episodes, catalogue=CATALOGUE)
        elapsed = time.perf_counter() - started
    assert result.splits["train"].success_rate == 1.0, "the harness must replay every stored plan"
    return elapsed


FRESH = """
import json, sys, time
from pathlib import Path
try:
    from langbench.runs.llm.loopback import ChatServer, instruction_of
    from langbench.runs.llm import ClientSettings, LLMPlayer, LLMRun, Protocol
    from langbench.runs.loop import evaluate
    def run(directory, server, protocol):
        llm = LLMRun(ClientSettings(model="loopback", base_url=server.url, retry_delay=0.01), protocol, concurrency=1)
        return evaluate(directory, LLMPlayer(llm))
except ImportError:  # a checkout from before the harness left env/ (0.4.0)
    from langbench.env.llm.loopback import ChatServer, instruction_of
    from langbench.env.llm import ClientSettings, LLMRun, Protocol, evaluate_llm
    def run(directory, server, protocol):
        return evaluate_llm(directory, LLMRun(ClientSettings(model="loopback", base_url=server.url, retry_delay=0.01), protocol, concurrency=1))
directory, protocol, plans = Path(sys.argv[1]), Protocol(sys.argv[2]), json.loads(Path(sys.argv[3]).read_text())
def respond(body):
    plan = plans[instruction_of(body)]
    if protocol is Protocol.PLAN:
        return "\\n".join(plan)
    turn = sum(m["role"] == "assistant" for m in body["messages"])
    return plan[turn] if turn < len(plan) else "STOP"
with ChatServer(respond) as server:
    run(directory, server, protocol)  # warm: imports, catalogue, connection
    started = time.process_time()
    result = run(directory, server, protocol)
    print(time.process_time() - started)
"""


def fresh_seconds(checkout: Path, directory: Path, protocol: Protocol, plans_file: Path) -> float:
    """CPU seconds of one harness run in a fresh process under `checkout`'s code (its warm-up run left out)."""
    import os
    import subprocess
    import sys

    env = {**os.environ, "PYTHONPATH": str(checkout), "OPENAI_API_KEY": "loopback"}
    done = subprocess.run([sys.executable, "-c", FRESH, str(directory), protocol.value, str(plans_file)], check=True,
                          capture_output=True, text=True, env=env, cwd=checkout)
    return float(done.stdout.strip().splitlines()[-1])


def against_baseline(checkout: Path, directory: Path, plans: dict[str, list[str]], skills: int, repeats: int) -> None:
    """Item 4: this tree against the checkout, alternating, best of `repeats`."""
    import json

    plans_file = directory.parent / "plans.json"
    plans_file.write_text(json.dumps(plans))
    here = Path(__file__).resolve().parents[1]
    print(f"{'harness CPU per skill, fresh processes, best of ' + str(repeats):<52}{'this tree':>10}{'baseline':>10}{'ratio':>8}")
    for protocol in (Protocol.PLAN, Protocol.REPLAN):
        ours, theirs = [], []
        for _ in range(repeats):
            ours.append(fresh_seconds(here, directory, protocol, plans_file))
            theirs.append(fresh_seconds(checkout, directory, protocol, plans_file))
        print(f"  {protocol.value:<50}{1e6 * min(ours) / skills:>8.0f}us{1e6 * min(theirs) / skills:>8.0f}us{min(ours) / min(theirs):>8.3f}")


def cache_costs(requests: int) -> tuple[float, float, float]:
    """Seconds per request: plain (no cache), sent and stored (a miss), answered from the cache (a hit)."""
    conversations = [[{"role": "system", "content": "You control a robot. " * 60}, {"role": "user", "content": f"Instruction: task {i}"}]
                     for i in range(requests)]

    async def timed(client: ChatClient) -> float:
        started = time.perf_counter()
        for messages in conversations:
            await client.chat(messages)
        return (time.perf_counter() - started) / requests

    async def measure(url: str, directory: Path) -> tuple[float, float, float]:
        settings = ClientSettings(model="loopback", base_url=url, retry_delay=0.01)
        plain_client = ChatClient(settings)
        await plain_client.chat(conversations[0])  # warm: connection pool
        plain = await timed(plain_client)
        await plain_client.close()
        cached_client = ChatClient(settings, ReplyCache(directory, CacheMode.READ_WRITE))
        miss, hit = await timed(cached_client), await timed(cached_client)
        await cached_client.close()
        return plain, miss, hit

    with ChatServer(lambda body: "nav(sofa)\nSTOP") as server, tempfile.TemporaryDirectory() as tmp:
        return asyncio.run(measure(server.url, Path(tmp)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=48)
    parser.add_argument("--latency", type=float, default=0.1, help="simulated model latency in seconds")
    parser.add_argument("--requests", type=int, default=400, help="requests for the cache figures")
    parser.add_argument("--baseline", type=Path, default=None, help="a checkout whose harness is timed against this tree's (item 4 only)")
    parser.add_argument("--repeats", type=int, default=5, help="runs of each side for --baseline")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        directory = Path(tmp) / "train"
        generate_split(GenerateSettings(load_splits()["train"], args.episodes, seed=3, workers=1, shard_size=args.episodes), directory)
        episodes = list(EpisodeStore([directory]))
        plans = {e.instruction: e.plan for e in episodes}
        if len(plans) != len(episodes):
            raise SystemExit("two episodes share an instruction; try another --episodes")
        skills = sum(len(e.plan) for e in episodes[1:])  # the marginal runs skip the first episode
        if args.baseline is not None:
            against_baseline(args.baseline.resolve(), directory, plans, sum(len(e.plan) for e in episodes), args.repeats)
            return
        plain_steps(directory, [e.plan for e in episodes], 1)  # warm
        seconds, stepped = plain_steps(directory, [e.plan for e in episodes], 20)
        base = seconds / stepped
        harness(directory, plans, Protocol.PLAN, False, 1, 0.0)  # warm: imports, connection pool
        print(f"{args.episodes} train episodes ({skills} skills after the first); baseline: plain env.step {1e6 * base:.1f} us per skill")
        print(f"{'zero model latency, concurrency 1':<52}{'us/skill':>10}{'x env.step':>12}")
        for label, protocol, one in (("plan: whole plan in one reply", Protocol.PLAN, False), ("replan: one skill per reply", Protocol.REPLAN, True)):
            per_skill = marginal(directory, plans, protocol, one, 1, 0.0) / skills
            print(f"  {label:<50}{1e6 * per_skill:>10.0f}{per_skill / base:>12.0f}")
        print(f"{f'{1000 * args.latency:.0f} ms model latency, plan protocol':<52}{'episodes/s':>10}{'x conc. 1':>12}")
        single = (args.episodes - 1) / marginal(directory, plans, Protocol.PLAN, False, 1, args.latency)
        for concurrency in (1, 16):
            rate = single if concurrency == 1 else (args.episodes - 1) / marginal(directory, plans, Protocol.PLAN, False, concurrency, args.latency)
            print(f"  {f'concurrency {concurrency}':<50}{rate:>10.1f}{rate / single:>12.1f}")
    plain, miss, hit = cache_costs(args.requests)
    print(f"{f'reply cache, {args.requests} requests, zero model latency':<52}{'us/req':>10}{'x plain':>12}")
    for label, seconds in (("plain request, no cache (baseline)", plain), ("cache miss: sent and stored", miss), ("cache hit", hit)):
        print(f"  {label:<50}{1e6 * seconds:>10.0f}{seconds / plain:>12.3f}")


if __name__ == "__main__":
    main()
