"""What looking at results costs: trajectory logs during `evaluate`, and `langbench report` over 1,000 episodes.

    python bench/trajectories.py [--episodes-per-split 91] [--repeats 3] [--baseline CHECKOUT]

1. `evaluate --agent explorer` over every split (11 x 91 = 1,001 episodes by default) with `--log-dir`
   against the same evaluation without it, in this run, alternating, best of --repeats each. Target:
   the log costs at most 25%. Failure labels and records are computed in both (evaluate prints the
   label shares either way); with --baseline CHECKOUT the same evaluation also runs under that
   checkout's code (PYTHONPATH=CHECKOUT, e.g. a tree from before trajectories existed), which shows
   what building records and labels costs on its own.
2. `langbench report` over that run: wall and CPU seconds. Target: under 60 s.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from langbench.runs.agents import agent_factory
from langbench.runs.loop import evaluate_dataset
from langbench.pipeline.generate import GenerateSettings, generate_split
from langbench.episodes.splits import load_splits
from langbench.report.site import write_report

HERE = Path(__file__).resolve().parents[1]
LOG_TARGET = 1.25
REPORT_TARGET = 60.0


def timed_evaluation(data: Path, log_dir: Path | None) -> float:
    """CPU seconds of one evaluation (on a shared machine, less noisy than wall time; the evaluation is single-threaded)."""
    started = time.process_time()
    evaluate_dataset(data, agent_factory("explorer"), log_dir=log_dir)
    return time.process_time() - started


def baseline_seconds(checkout: Path, data: Path) -> float:
    """CPU seconds of the same evaluation under a checkout's code, timed inside a fresh process of its own (imports excluded)."""
    code = ("import sys, time; from pathlib import Path\n"
            "try:\n    from langbench.runs.agents import agent_factory; from langbench.runs.loop import evaluate_dataset\n"
            "except ImportError:  # a checkout from before the harness left env/ (0.4.0)\n"
            "    from langbench.env.agents import agent_factory; from langbench.env.evaluate import evaluate_dataset\n"
            "t = time.process_time(); evaluate_dataset(Path(sys.argv[1]), agent_factory('explorer')); print(time.process_time() - t)")
    env = {**os.environ, "PYTHONPATH": str(checkout)}
    result = subprocess.run([sys.executable, "-c", code, str(data)], check=True, capture_output=True, text=True, env=env, cwd=checkout)
    return float(result.stdout.strip())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes-per-split", type=int, default=91)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--baseline", type=Path, help="a checkout whose evaluate is timed too (PYTHONPATH=it)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as work:
        root = Path(work)
        for spec in load_splits().values():
            generate_split(GenerateSettings(spec, args.episodes_per_split, seed=0, workers=os.cpu_count() or 1), root / "data" / spec.name)
        episodes = args.episodes_per_split * len(load_splits())
        plain, logged, fresh, base = [], [], [], []
        for repeat in range(args.repeats):  # alternating, so that a change of load falls on every column alike
            plain.append(timed_evaluation(root / "data", None))
            logged.append(timed_evaluation(root / "data", root / f"log{repeat}"))
            if args.baseline is not None:
                fresh.append(baseline_seconds(HERE, root / "data"))
                base.append(baseline_seconds(args.baseline, root / "data"))
        print(f"evaluate --agent explorer, {episodes} episodes, CPU seconds, best of {args.repeats}:")
        print(f"  without --log-dir {min(plain):7.2f} s")
        print(f"  with --log-dir    {min(logged):7.2f} s  ratio {min(logged) / min(plain):.3f} (target <= {LOG_TARGET})")
        if args.baseline is not None:
            print(f"  in a fresh process, without --log-dir: this tree {min(fresh):.2f} s, baseline checkout {min(base):.2f} s: "
                  f"{min(fresh) / min(base):.3f}x")
        cpu, started = time.process_time(), time.perf_counter()
        site = write_report([root / "log0"], root / "site")
        wall, cpu = time.perf_counter() - started, time.process_time() - cpu
        print(f"langbench report, {site.episodes} episodes, {site.files} files: {wall:.1f} s wall, {cpu:.1f} s CPU "
              f"(target < {REPORT_TARGET:.0f} s)")


if __name__ == "__main__":
    main()
