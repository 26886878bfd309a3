"""The cost of running an agent in its own process: the explorer stepped through evaluate in our process
(the baseline) against the same explorer behind the sandbox's pipe (JSON frames, one per reset() and
act()), unsealed and sealed (bubblewrap, where this machine allows it).

    python bench/sandbox.py [--episodes 40] [--repeats 5]

All runs play the same episodes with the same evaluate loop; the ratio is per environment step,
agent and env included, and the difference is what one round trip to the agent's process costs.
The process's start (a fresh interpreter, sealed: in new namespaces) is paid once per evaluation
and reported apart.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from langbench.runs.agents import ExplorerAgent
from langbench.runs.loop import evaluate_dataset
from langbench.sandbox.process import AgentProcess, SandboxedFactory
from langbench.sandbox.seal import Containment, Seal, unsealable
from langbench.pipeline.generate import GenerateSettings, generate_split
from langbench.episodes.splits import load_splits

EXPLORER = "langbench.runs.explorer:ExplorerAgent"


def seconds_per_step(directory: Path, factory: object, repeats: int) -> tuple[float, int]:
    """Mean wall time per env step over `repeats` evaluations of the split, and the steps of one."""
    steps, started = 0, time.perf_counter()
    for _ in range(repeats):
        result = evaluate_dataset(directory, factory)  # type: ignore[arg-type]
        steps += sum(outcome.steps for outcome in result.splits["train"].outcomes)
    return (time.perf_counter() - started) / steps, steps // repeats


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=40)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        directory = Path(tmp) / "train"
        generate_split(GenerateSettings(load_splits()["train"], args.episodes, seed=1, workers=1, shard_size=args.episodes), directory)
        seconds_per_step(directory, ExplorerAgent, 1)  # warm: shards read, caches filled
        kinds = {"unsealed": Seal.OFF} if unsealable() else {"unsealed": Seal.OFF, "sealed": Seal.REQUIRED}
        processes, starts = {}, {}
        for kind, sealing in kinds.items():
            started = time.perf_counter()
            processes[kind] = AgentProcess(EXPLORER, containment=Containment(sealing))
            starts[kind] = time.perf_counter() - started
            seconds_per_step(directory, SandboxedFactory(processes[kind]), 1)
        base, steps = seconds_per_step(directory, ExplorerAgent, args.repeats)
        child = {kind: seconds_per_step(directory, SandboxedFactory(process), args.repeats)[0] for kind, process in processes.items()}
        for process in processes.values():
            process.close()
    print(f"{args.episodes} episodes, {steps} steps per evaluation, {args.repeats} evaluations each"
          + (f"; not sealed here: {unsealable()}" if unsealable() else ""))
    print(f"{'explorer':<36}{'us/step':>10}{'x baseline':>12}{'start s':>10}")
    print(f"{'in our process (baseline)':<36}{base * 1e6:>10.1f}{1.0:>12.2f}")
    for kind, seconds in child.items():
        print(f"{'in its own process, ' + kind:<36}{seconds * 1e6:>10.1f}{seconds / base:>12.2f}{starts[kind]:>10.2f}")
        print(f"  one round trip {kind} costs {(seconds - base) * 1e6:.1f} us per step")


if __name__ == "__main__":
    main()
