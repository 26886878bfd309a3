"""The outputs of fixed evaluation runs, to diff between two versions of the harness (timestamps taken out).

    python bench/fixed_runs.py --out DIR [--checkout PATH]

Makes (once, kept in DIR/data) a small dataset of every split and a tiny behaviour-cloning run, then runs
`langbench evaluate --json --log-dir` through the command line of the checkout at PATH (default: this one)
for each kind of player: random, explorer, a sandboxed module:Class agent, the learned agent, and a
language model (a scripted loopback chat server replaying the stored plans, with repeats and one
episode that fails). It writes DIR/<label>/<player>/{result.json, trajectories.jsonl} with the
`started` and `finished` stamps and request latencies removed, records in (split, episode, repeat) order. Two labels of the same DIR compare with `diff -r`.
"""

from __future__ import annotations

import argparse
import gzip
import json
import os
import subprocess
import sys
import zlib
from pathlib import Path

from langbench.runs.llm.loopback import ChatServer, instruction_of

HERE = Path(__file__).resolve().parents[1]
AGENT = '''
import numpy as np

class EightRandom:
    """Eight random actions from its own generator, then STOP: a plain user agent."""

    def __init__(self, action_names, rng):
        self.names = list(action_names)
        self.rng = rng

    def reset(self, observation, info):
        self.steps = 0

    def act(self, observation):
        self.steps += 1
        if self.steps > 8:
            return self.names.index("STOP")
        return int(self.rng.integers(len(self.names)))
'''


def langbench(checkout: Path, *args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(checkout)}
    return subprocess.run([sys.executable, "-m", "langbench", *args], env=env, cwd=cwd or checkout, capture_output=True, text=True)


def prepare(out: Path) -> Path:
    """The dataset and the tiny BC run, made once with this checkout's code."""
    data = out / "data"
    if not (data / "train" / "manifest.json").exists():
        run = langbench(HERE, "generate", "--split", "all", "--num-episodes", "12", "--seed", "5", "--out", str(data), "--workers", "2")
        if run.returncode:
            sys.exit(run.stderr)
    if not (out / "bc" / "config.json").exists():
        run = langbench(HERE, "train", "--algo", "bc", "--data", str(data), "--out", str(out / "bc"), "--epochs", "2", "--workers", "1")
        if run.returncode:
            sys.exit(run.stderr)
    (out / "agent").mkdir(exist_ok=True)
    (out / "agent" / "eight_random.py").write_text(AGENT)
    return data


def plans(data: Path) -> dict[str, list[str]]:
    """Each instruction's stored plan, every split."""
    found: dict[str, list[str]] = {}
    for shard in sorted(data.glob("*/*.jsonl.gz")):
        with gzip.open(shard, "rt") as lines:
            for line in lines:
                episode = json.loads(line)
                found[episode["instruction"]] = episode["plan"]
    return found


def keep(run: subprocess.CompletedProcess[str], log_dir: Path, into: Path) -> None:
    into.mkdir(parents=True, exist_ok=True)
    if run.returncode not in (0, 3):
        sys.exit(f"{into.name}: exit {run.returncode}: {run.stderr[-2000:]}")
    (into / "result.json").write_text(run.stdout)
    records = []
    for line in (log_dir / "trajectories.jsonl").read_text().splitlines():
        record = json.loads(line)
        record.pop("started", None)
        record.pop("finished", None)
        for request in record.get("requests") or []:
            request.pop("latency", None)
        records.append(record)
    records.sort(key=lambda r: (r["split"], r["episode_id"], r.get("repeat", 0)))  # finishing order follows the server's timing
    (into / "trajectories.jsonl").write_text("".join(json.dumps(r, sort_keys=True) + "\n" for r in records))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--checkout", type=Path, default=HERE)
    parser.add_argument("--label", default=None, help="Subdirectory of --out for this checkout's outputs [default: the checkout's git head].")
    args = parser.parse_args()
    out = args.out.resolve()
    data = prepare(out)
    label = args.label or subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=args.checkout, capture_output=True, text=True).stdout.strip()
    logs = out / "logs" / label
    common = ("--data", str(data), "--max-episodes", "6", "--json", "--no-verify")
    players = {
        "random": ("--agent", "random", "--seed", "3"),
        "explorer": ("--agent", "explorer"),
        "sandboxed": ("--agent", "eight_random:EightRandom", "--seed", "4"),
        "learned": ("--agent", "learned", "--checkpoint", str(out / "bc")),
    }
    for name, options in players.items():
        log_dir = logs / name
        run = langbench(args.checkout.resolve(), "evaluate", *options, *common, "--log-dir", str(log_dir), cwd=out / "agent")
        keep(run, log_dir, out / label / name)
        print(f"{name}: {run.returncode}")
    known = plans(data)

    def respond(body: dict) -> str:
        """The stored plan, but no plan for one instruction in four (by its crc32): failed episodes in every repeat."""
        instruction = instruction_of(body)
        if zlib.crc32(instruction.encode()) % 4 == 0:
            return "I do not know."
        return "\n".join([*known.get(instruction, []), "STOP"])

    with ChatServer(respond) as server:
        log_dir = logs / "llm"
        run = langbench(args.checkout.resolve(), "evaluate", "--agent", "llm", "--model", "scripted", "--base-url", server.url,
                        "--repeats", "2", "--seed", "7", "--concurrency", "3", *common, "--log-dir", str(log_dir), cwd=out / "agent")
        keep(run, log_dir, out / label / "llm")
        print(f"llm: {run.returncode}")
    print(f"outputs -> {out / label}")


if __name__ == "__main__":
    main()
